# mode: optimize
# expect: bad_opt_fixed.yaml:8:5: 'load' is both fixed under parameters (line 4) and a variable
model: otto
parameters: {load: 395}
optimize:
  maximize: power
  variables:
    load: {from: 100, to: 1500}
