# mode: optimize
# expect: bad_opt_with_axes.yaml:7:1: 'axes' cannot be combined with 'optimize' (line 4): a spec either sweeps (axes, design or cases) or optimizes
model: otto
optimize:
  maximize: power
  variables: {load: {from: 100, to: 1500}}
axes: {load: {values: [200]}}
