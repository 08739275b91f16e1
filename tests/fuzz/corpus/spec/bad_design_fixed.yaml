# expect: bad_design_fixed.yaml:8:5: 'mass' is both fixed under parameters (line 3) and a design range
model: otto
parameters: {mass: 5 kg}
design:
  kind: random
  samples: 10
  ranges:
    mass: {from: 3, to: 8}
