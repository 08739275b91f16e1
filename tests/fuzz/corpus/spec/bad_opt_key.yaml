# mode: optimize
# expect: bad_opt_key.yaml:7:3: unknown key 'max_eval' in optimize (did you mean 'max_evals'?)
model: otto
optimize:
  maximize: power
  variables: {load: {from: 100, to: 1500}}
  max_eval: 100
