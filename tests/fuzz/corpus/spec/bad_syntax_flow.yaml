# expect: bad_syntax_flow.yaml:5:11: YAML syntax error: did not find expected ',' or '}' (while parsing a flow mapping at line 4, column 11)
model: otto
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 7
integrator: {steps_per_cycle: 200}
