# expect: bad_type_mapping.yaml:4:9: mass: expected a single value, found a mapping
model: otto
parameters:
  mass: {value: 5 kg}
axes:
  load: {values: [200, 400]}
