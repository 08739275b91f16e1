# A Latin hypercube over four parameters.
model: otto
parameters: {eta_comb: 0.5}
design:
  kind: lhs
  samples: 97
  seed: 7
  ranges:
    bore: {from: 45 mm, to: 60 mm}
    stroke: {from: 30 mm, to: 40 mm}
    mass: {from: 3 kg, to: 8 kg}
    load: {from: 200, to: 800}
