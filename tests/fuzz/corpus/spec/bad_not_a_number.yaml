# expect: bad_not_a_number.yaml:4:9: mass: 'five kg' is not a number
model: otto
parameters:
  mass: five kg
axes:
  load: {values: [200, 400]}
