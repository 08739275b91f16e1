# mode: optimize
# expect: bad_opt_constraint_name.yaml:8:5: unknown output 'frequency' (expected one of: f_n, f_air, f_d, zeta, f, x_tdc_r, x_tdc_l, amplitude, cr_eff, gap, p_max, v_max, power, efficiency, cycles, t_conv, dp_comb, q_comb, T_max, gamma_eff)
model: otto
optimize:
  maximize: power
  variables: {load: {from: 100, to: 1500}}
  constraints:
    frequency: {min: 20 Hz}
