# mode: optimize
# expect: bad_opt_output.yaml:5:13: unknown output 'powr' (did you mean 'power'?)
model: otto
optimize:
  maximize: powr
  variables: {load: {from: 100, to: 1500}}
