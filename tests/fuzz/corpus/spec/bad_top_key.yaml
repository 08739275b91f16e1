# expect: bad_top_key.yaml:3:1: unknown key 'axis' (did you mean 'axes'?)
model: otto
axis:
  stroke: {from: 30 mm, to: 36 mm, num: 7}
