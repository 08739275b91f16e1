# mode: optimize
# expect: bad_opt_both.yaml:6:3: optimize: give maximize or minimize, not both
model: otto
optimize:
  maximize: power
  minimize: p_max
  variables: {load: {from: 100, to: 1500}}
