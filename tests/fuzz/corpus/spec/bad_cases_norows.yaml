# expect: bad_cases_norows.csv:2:1: no cases: the header is not followed by any row
model: otto
cases: bad_cases_norows.csv
