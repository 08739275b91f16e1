# expect: bad_design_range_key.yaml:7:28: unknown key 'num' in range 'mass' (expected one of: from, to)
model: otto
design:
  kind: lhs
  samples: 10
  ranges:
    mass: {from: 3, to: 8, num: 5}
