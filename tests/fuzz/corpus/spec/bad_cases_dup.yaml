# expect: bad_cases_dup.csv:1:13: column 'load' appears twice (first in column 1 of the header)
model: otto
cases: bad_cases_dup.csv
