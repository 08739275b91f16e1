# mode: optimize
# expect: bad_opt_constraint_unit.yaml:8:16: gap: unit 'bar' is a pressure, but a length is needed (m, mm, cm, um)
model: otto
optimize:
  maximize: power
  variables: {load: {from: 100, to: 1500}}
  constraints:
    gap: {min: 1 bar}
