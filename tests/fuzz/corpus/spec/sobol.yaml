# The first Sobol points, scaled to the ranges.
model: ideal
design:
  kind: sobol
  samples: 8
  ranges:
    stroke: {from: 30 mm, to: 38 mm}
    p_intake: {from: 1 bar, to: 2 bar}
    mass: {from: 2 kg, to: 6 kg}
