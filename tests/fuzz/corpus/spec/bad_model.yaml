# expect: bad_model.yaml:2:8: unknown model 'ottto' (did you mean 'otto'?)
model: ottto
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 7}
