# expect: bad_missing_num.yaml:4:3: axis 'stroke': missing key 'num' (an axis is {from: A, to: B, num: N} or {values: [...]})
model: otto
axes:
  stroke:
    from: 30 mm
    to: 36 mm
