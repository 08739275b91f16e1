# expect: bad_cases_number.csv:4:6: '3O' is not a number (column 'stroke', in mm)
model: otto
cases: bad_cases_number.csv
