# mode: optimize
# expect: bad_opt_starts.yaml:7:11: starts: expected a whole number, found 'many'
model: otto
optimize:
  maximize: power
  variables: {load: {from: 100, to: 1500}}
  starts: many
