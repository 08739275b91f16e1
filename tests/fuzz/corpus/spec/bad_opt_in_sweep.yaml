# expect: bad_opt_in_sweep.yaml:3:1: this is an optimize spec ('optimize:'); run it with fpeg optimize, or give a sweep (axes, design or cases)
model: otto
optimize:
  maximize: power
  variables: {load: {from: 100, to: 1500}}
