# Cases from a CSV file next to this spec.
model: realgas
parameters:
  eta_comb: 0.5
integrator:
  gamma_model: constant
cases: cases.csv
