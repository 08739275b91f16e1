# An optimize section with every key.
model: otto
parameters: {eta_comb: 0.5}
optimize:
  maximize: power
  variables:
    load:   {from: 100, to: 1500}
    stroke: {from: 25 mm, to: 45 mm, start: 35 mm}
  constraints:
    gap:   {min: 1 mm}
    p_max: {max: 80 bar}
    f:     {min: 20 Hz, max: 40 Hz}
  algorithm: LN_COBYLA
  starts: 8
  max_evals: 4000
  max_time: 90 s
  xtol_rel: 1e-5
  ftol_rel: 1e-7
  seed: 99
output: opt.h5
