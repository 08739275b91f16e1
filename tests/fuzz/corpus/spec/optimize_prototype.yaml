# optimize_prototype.yaml: the operating point of maximum electrical power.
#
# What it answers: which bore, stroke, moving mass and load give the most
# electric power without the piston coming closer than 1 mm to its head, with
# the peak cylinder pressure under 80 bar and the frequency between 20 and
# 40 Hz?  (Comment out `bore` below to keep the prototype's 52.5 mm bore.)
#
# Every evaluation is one simulated case: the prototype of MODEL.md with the
# `parameters:` below, plus the variables' values.  A case whose status is
# not ok (collision, stalled, ...) counts as infeasible.
#
# Run it:
#   fpeg optimize sweeps/optimize_prototype.yaml          # -> optimize_prototype_opt.h5
#   fpeg optimize sweeps/optimize_prototype.yaml --json   # one JSON object
#   fpeg optimize sweeps/optimize_prototype.yaml -v       # also every start
# The file holds every evaluation (dimension `eval`) and the best design
# (groups `best` and `best_refined`, the latter simulated at 4x steps):
#   /usr/bin/python3 -c "import xarray as x; print(x.open_dataset('optimize_prototype_opt.h5'))"
#
# Values take units (mm, bar, kg, Hz, ...); a bare number is SI.

title: "Maximum power of the prototype FPEG under gap, pressure and frequency limits"
model: otto                 # linear | ideal | otto | realgas

parameters:                 # fixed for every evaluation; the rest keep MODEL.md defaults
  eta_comb: 0.5             # half the fuel energy is released (see fig3.yaml)

optimize:
  maximize: power           # any output of MODEL.md; or minimize: ...
  variables:                # the inputs to search, each over [from, to]
    load:   {from: 100, to: 1500}                 # N s/m
    stroke: {from: 25 mm, to: 45 mm, start: 35 mm}
    mass:   {from: 2 kg, to: 10 kg}
    bore:   {from: 40 mm, to: 70 mm}
  constraints:              # bounds on outputs: min, max or both
    gap:   {min: 1 mm}      # closest approach of a piston to its head
    p_max: {max: 80 bar}    # peak cylinder pressure
    f:     {min: 20 Hz, max: 40 Hz}   # limit-cycle frequency
  # auto: a Sobol sample of a quarter of max_evals over the whole box, then
  # local LN_COBYLA searches from its `starts` best distinct points (and from
  # the `start:` values above, the other variables at their defaults).  Any
  # derivative-free NLopt algorithm may be named instead: LN_COBYLA,
  # LN_BOBYQA, LN_SBPLX, AUGLAG+LN_SBPLX, GN_DIRECT_L, GN_ISRES, ...
  algorithm: auto
  starts: 8
  max_evals: 4000           # simulated cases in all
  # max_time: 60 s          # wall-clock limit; Ctrl-C also stops cleanly
  # xtol_rel: 1e-6          # local searches stop when steps fall below this
  seed: 1                   # same seed, same answer, whatever the threads
