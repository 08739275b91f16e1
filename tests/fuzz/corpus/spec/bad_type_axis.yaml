# expect: bad_type_axis.yaml:4:9: axis 'load': expected {from: A, to: B, num: N} or {values: [...]}, found a list
model: otto
axes:
  load: [200, 400]
