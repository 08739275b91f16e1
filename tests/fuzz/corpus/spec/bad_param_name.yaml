# expect: bad_param_name.yaml:12:5: unknown parameter 'strok' (did you mean 'stroke'?)
#
# The paper's Fig. 3 map with a typo in an axis name.
model: otto
parameters:
  eta_comb: 0.5

axes:
    p_intake:
      {from: 1.2 bar, to: 2.0 bar, num: 41}
    # stroke from 30 to 36 mm
    strok: {from: 30 mm, to: 36 mm, num: 31}
