# expect: bad_num_fraction.yaml:6:10: num: expected a whole number, found '7.5'
model: otto
axes:
  stroke:
    from: 30 mm
    num: 7.5
    to: 36 mm
