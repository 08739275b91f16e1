# expect: bad_cases_missing.yaml:3:8: cases: cannot read '
model: otto
cases: no_such_file.csv
