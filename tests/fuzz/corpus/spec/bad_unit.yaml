# expect: bad_unit.yaml:7:13: stroke: unit 'bar' is a pressure, but a length is needed (m, mm, cm, um)
model: otto
axes:
  load: {values: [200, 400]}
parameters:
  mass: 5 kg
  stroke:   30 bar
