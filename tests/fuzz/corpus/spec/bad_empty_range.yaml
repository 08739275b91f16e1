# expect: bad_empty_range.yaml:4:28: axis 'stroke': empty range: from '3 cm' equals to '30 mm' but num is 7 (use num: 1, or values:)
model: otto
axes:
  stroke: {from: 3 cm, to: 30 mm, num: 7}
