# mode: optimize
# expect: bad_opt_constraint_inverted.yaml:8:26: constraint 'f': inverted range: min '40 Hz' is above max '20 Hz'
model: otto
optimize:
  maximize: power
  variables: {load: {from: 100, to: 1500}}
  constraints:
    f: {min: 40 Hz, max: 20 Hz}
