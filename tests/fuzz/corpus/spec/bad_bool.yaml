# expect: bad_bool.yaml:3:26: accelerate: expected true or false, found 'maybe'
model: otto
integrator: {accelerate: maybe}
axes: {load: {values: [200]}}
