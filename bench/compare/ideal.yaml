# Build-comparison grid for the ideal model (bench/compare_builds.py): corners
# that collide, stall and run, ~2,000 cases.
model: ideal
parameters: {T_intake: 310 K}
axes:
  p_intake: {from: 0.8 bar, to: 2.2 bar, num: 10}
  stroke:   {from: 25 mm, to: 45 mm, num: 8}
  load:     {values: [0, 150, 395, 900, 3000]}
  eta_comb: {values: [0.2, 0.5, 1.0]}
  mass:     {values: [2 kg, 6 kg]}
