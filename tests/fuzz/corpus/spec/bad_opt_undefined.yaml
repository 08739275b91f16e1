# mode: optimize
# expect: bad_opt_undefined.yaml:5:13: output 'T_max' is not defined for model otto
model: otto
optimize:
  minimize: T_max
  variables: {load: {from: 100, to: 1500}}
