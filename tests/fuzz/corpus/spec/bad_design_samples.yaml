# expect: bad_design_samples.yaml:3:33: samples: must be between 1 and 10000000, found 0
model: otto
design: {kind: random, samples: 0, ranges: {mass: {from: 3 kg, to: 8 kg}}}
