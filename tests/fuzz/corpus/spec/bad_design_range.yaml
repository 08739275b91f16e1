# expect: bad_design_range.yaml:7:28: range 'mass': empty range: from '3 kg' equals to '3000 g'
model: otto
design:
  kind: lhs
  samples: 10
  ranges:
    mass: {from: 3 kg, to: 3000 g}
