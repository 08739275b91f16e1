# Uniform random samples; the seed decides them.
model: otto
design: {kind: random, samples: 1000, seed: 12345, ranges: {load: {from: 100, to: 300}, stroke: {from: 30 mm, to: 40 mm}}}
