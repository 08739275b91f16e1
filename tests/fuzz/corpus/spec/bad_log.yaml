# expect: bad_log.yaml:4:18: axis 'c_visc': log spacing needs from and to above zero, found from '0'
model: otto
axes:
  c_visc: {from: 0, to: 10, num: 5, spacing: log}
