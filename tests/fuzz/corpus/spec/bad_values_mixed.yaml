# expect: bad_values_mixed.yaml:4:30: axis 'load': 'num' cannot be combined with 'values' (line 4)
model: otto
axes:
  load: {values: [200, 400], num: 3}
