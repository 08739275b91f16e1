# expect: bad_fixed_and_axis.yaml:7:3: 'stroke' is both fixed under parameters (line 4) and an axis
model: otto
parameters:
  stroke: 35 mm
  mass: 5 kg
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 7}
