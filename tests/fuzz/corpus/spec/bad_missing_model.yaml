# expect: bad_missing_model.yaml:2:1: missing key 'model' (one of: linear, ideal, otto, realgas)
parameters: {mass: 5 kg}
axes:
  stroke: {from: 30 mm, to: 36 mm, num: 7}
