# expect: bad_syntax.yaml:5:13: YAML syntax error: mapping values are not allowed in this context
model: otto
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 7}
  mass: 5 kg: 3
