# expect: bad_inverted.yaml:4:29: axis 'stroke': inverted range: from '36 mm' is above to '30 mm'
model: otto
axes:
  stroke: {from: 36 mm, to: 30 mm, num: 7}
