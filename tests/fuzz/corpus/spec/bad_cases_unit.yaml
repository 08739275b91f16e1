# expect: bad_cases_unit.csv:1:14: stroke: unit 'bar' is a pressure, but a length is needed (m, mm, cm, um)
model: otto
cases: bad_cases_unit.csv
