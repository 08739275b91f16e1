# expect: bad_two_docs.yaml:6:1: a second YAML document: a spec file holds one (remove the '---' line)
model: otto
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 7}
---
model: ideal
