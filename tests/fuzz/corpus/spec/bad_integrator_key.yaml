# expect: bad_integrator_key.yaml:5:3: unknown key 'step_per_cycle' in integrator (did you mean 'steps_per_cycle'?)
model: otto
axes: {load: {values: [200]}}
integrator:
  step_per_cycle: 300
