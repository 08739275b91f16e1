# expect: bad_design_kind.yaml:4:9: design: unknown kind 'lhd' (did you mean 'lhs'?)
model: otto
design:
  kind: lhd
  samples: 10
  ranges: {mass: {from: 3 kg, to: 8 kg}}
