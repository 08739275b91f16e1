# calibrate_prototype.yaml: the paper's prototype with its losses switched on,
# calibrated to the measured frequency.
#
# What it answers: which combustion efficiency and heat-transfer scale make
# the prototype (MODEL.md's defaults: 52.5 mm bore, 35 mm stroke, 5 kg,
# 395 N s/m) run at the 20.8 Hz measured by Jia et al. (2016, quoted in the
# paper), once it burns over 2 ms from a spark, loses heat to 450 K walls
# (Hohenberg, scaled), has 80 N of friction and a resistive generator
# circuit?  The paper gives the frequency only, so one target meets two
# unknowns: the answer is one point of a line of (eta_comb, ht_scale) pairs
# that all run at 20.8 Hz (the README reports it and the trade-off).  With
# position-triggered ignition the engine turns back just past its spark, so
# the amplitude follows from ignition_gap (10 mm: 25 mm), not from the fit.
#
#   fpeg optimize sweeps/calibrate_prototype.yaml          # -> calibrate_prototype_opt.h5
#   fpeg optimize sweeps/calibrate_prototype.yaml --json   # key "fit": target, value, rel_error
#
# The misfit minimised is sum weight ((output - target) / target)^2; the
# file's history holds it per evaluation (`objective`) and each fitted
# output (`fit_f`, with attributes fit_target and fit_weight).

title: "Prototype FPEG with losses, calibrated to the measured 20.8 Hz"
model: realgas

parameters:
  combustion: wiebe
  ignition_gap: 10 mm        # at 4 mm the lossy engine never sparks
  burn_duration: 2 ms
  heat_transfer: hohenberg
  f_coulomb: 80 N            # published FPEG friction: 60-100 N
  generator: circuit         # k_e 90 V s/m, r_coil 2 ohm, r_load 18.5 ohm
  l_coil: 10 mH

optimize:
  fit:
    f: {target: 20.8 Hz}
  variables:
    eta_comb: {from: 0.3, to: 1}
    ht_scale: {from: 0.5, to: 3}
  constraints:
    gap: {min: 1 mm}
  max_evals: 300
