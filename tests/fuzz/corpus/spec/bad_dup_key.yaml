# expect: bad_dup_key.yaml:6:3: duplicate key 'mass' in parameters (first at line 4)
model: otto
parameters:
  mass: 5 kg
  load: 395
  mass: 6 kg
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 7}
