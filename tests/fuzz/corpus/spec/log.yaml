# Log spacing, a single-point axis and a null parameters section.
model: linear
parameters:
axes:
  load: {from: 100, to: 1000, num: 4, spacing: log}
  mass: {from: 3 kg, to: 3 kg, num: 1}
  bore: {from: 50 mm, to: 60 mm, num: 1}
