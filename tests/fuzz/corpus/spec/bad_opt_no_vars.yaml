# mode: optimize
# expect: bad_opt_no_vars.yaml:4:1: optimize: missing key 'variables' (the inputs to vary, e.g. stroke: {from: 25 mm, to: 45 mm})
model: otto
optimize:
  maximize: power
