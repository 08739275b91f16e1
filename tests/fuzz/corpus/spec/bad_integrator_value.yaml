# expect: bad_integrator_value.yaml:5:20: integrator: steps_per_cycle must be between 8 and 10000000 (got 4)
model: otto
axes: {load: {values: [200]}}
integrator:
  steps_per_cycle: 4
