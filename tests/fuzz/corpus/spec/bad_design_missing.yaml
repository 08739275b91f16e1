# expect: bad_design_missing.yaml:3:1: design: missing key 'samples' (a design is {kind: lhs | sobol | random, samples: N, seed: S, ranges: {NAME: {from: A, to: B}, ...}})
model: otto
design:
  kind: sobol
  ranges: {mass: {from: 3, to: 8}}
