# expect: bad_spacing.yaml:4:46: axis 'c_visc': unknown spacing 'logarithmic' (expected one of: linear, log)
model: otto
axes:
  c_visc: {from: 1, to: 10, num: 5, spacing: logarithmic}
