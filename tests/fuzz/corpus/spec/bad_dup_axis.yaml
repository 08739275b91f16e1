# expect: bad_dup_axis.yaml:5:3: duplicate key 'stroke' in axes (first at line 4)
model: otto
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 7}
  stroke: {from: 40 mm, to: 46 mm, num: 7}
