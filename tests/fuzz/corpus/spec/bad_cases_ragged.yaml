# expect: bad_cases_ragged.csv:3:10: this row has 3 cells, but the header (line 1) has 2 columns
model: otto
cases: bad_cases_ragged.csv
