# expect: bad_cases_column.csv:2:14: unknown parameter 'strok' in the header (did you mean 'stroke'?)
model: otto
cases: bad_cases_column.csv
