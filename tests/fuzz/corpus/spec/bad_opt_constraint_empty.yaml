# mode: optimize
# expect: bad_opt_constraint_empty.yaml:8:5: constraint 'f': give min, max or both, e.g. {min: 1 mm}
model: otto
optimize:
  maximize: power
  variables: {load: {from: 100, to: 1500}}
  constraints:
    f: {}
