# mode: optimize
# expect: bad_sweep_in_opt.yaml:4:1: this is a sweep spec ('axes:'); run it with fpeg sweep, or give an 'optimize:' section
model: otto
axes: {load: {values: [200]}}
