# expect: bad_dup_top.yaml:5:1: duplicate key 'model' (first at line 2)
model: otto
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 7}
model: ideal
