# mode: optimize
# expect: bad_opt_start.yaml:7:45: variable 'stroke': start '50 mm' lies outside [from '25 mm', to '45 mm']
model: otto
optimize:
  maximize: power
  variables:
    stroke: {from: 25 mm, to: 45 mm, start: 50 mm}
