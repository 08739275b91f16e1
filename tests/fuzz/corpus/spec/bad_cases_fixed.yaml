# expect: bad_cases_fixed.csv:1:7: 'stroke' is both a column here and fixed under parameters: in the spec
model: otto
parameters: {stroke: 35 mm}
cases: bad_cases_fixed.csv
