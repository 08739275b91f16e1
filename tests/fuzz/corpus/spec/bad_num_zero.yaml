# expect: bad_num_zero.yaml:4:41: num: must be between 1 and 20000000, found 0
model: otto
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 0}
