# expect: bad_unit_unknown.yaml:4:29: stroke: unknown unit 'nm' (did you mean 'm'?)
model: otto
axes:
  stroke: {from: 30 mm, to: 36 nm, num: 7}
