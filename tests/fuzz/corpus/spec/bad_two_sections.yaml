# expect: bad_two_sections.yaml:5:1: 'design' cannot be combined with 'axes' (line 3): a sweep has exactly one of axes, design or cases
model: otto
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 7}
design: {kind: lhs, samples: 10, ranges: {mass: {from: 3, to: 8}}}
