# mode: optimize
# expect: bad_opt_none.yaml:4:1: optimize: missing key 'maximize' or 'minimize' (the output to optimise, e.g. maximize: power)
model: otto
optimize:
  variables: {load: {from: 100, to: 1500}}
