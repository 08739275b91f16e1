# expect: bad_t_max_unit.yaml:3:21: t_max: unit 'Hz' is a frequency, but a time is needed (s, ms, us, µs)
model: otto
integrator: {t_max: 20 Hz}
axes: {load: {values: [200]}}
