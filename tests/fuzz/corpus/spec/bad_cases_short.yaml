# expect: bad_cases_short.csv:3:4: this row has 1 cell, but the header (line 2) has 2 columns
model: otto
cases: bad_cases_short.csv
