# A small grid with units everywhere; test_spec checks every SI value.
model: otto
title: "grid fixture: units, a values list, integrator settings"
parameters:
  mass: 5.5 kg
  eta_comb: 50 %
  T_intake: 25 degC
  clearance: 2.7 mm
axes:
  p_intake: {from: 1.2 bar, to: 2.0 bar, num: 5}
  stroke:
    from: 30 mm
    to: 36 mm
    num: 4
    spacing: linear
  load: {values: [200, 395 N s/m, 0.6 kN s/m]}
integrator:
  steps_per_cycle: 300
  rtol: 1e-9
  max_cycles: 500
  t_max: 1500 ms
  accelerate: false
  time_transform: yes
output: grid.h5
