# expect: bad_axis_key.yaml:4:36: unknown key 'nmu' in axis 'stroke' (did you mean 'num'?)
model: otto
axes:
  stroke: {from: 30 mm, to: 36 mm, nmu: 7}
