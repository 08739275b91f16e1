# expect: bad_gamma_model.yaml:3:14: gamma_model applies to model realgas only (this spec's model is otto)
model: otto
integrator: {gamma_model: constant}
axes: {load: {values: [200]}}
