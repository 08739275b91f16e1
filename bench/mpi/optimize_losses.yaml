# bench/mpi/optimize_losses.yaml: an optimizer job heavy enough to time over
# MPI ranks (bench/RESULTS.md, "fpeg optimize over ranks"): the prototype's
# maximum-power problem (sweeps/optimize_prototype.yaml) with the losses on,
# so a case costs about 10x a loss-free otto case.
title: "Maximum power of the prototype with losses (MPI benchmark)"
model: otto

parameters:
  eta_comb: 0.5
  combustion: wiebe
  ignition_gap: 10 mm
  burn_duration: 2 ms
  heat_transfer: hohenberg
  f_coulomb: 80 N

optimize:
  maximize: power
  variables:
    load:   {from: 100, to: 1500}
    stroke: {from: 25 mm, to: 45 mm, start: 35 mm}
    mass:   {from: 2 kg, to: 10 kg}
    bore:   {from: 40 mm, to: 70 mm}
  constraints:
    gap:   {min: 1 mm}
    p_max: {max: 80 bar}
    f:     {min: 20 Hz, max: 40 Hz}
  algorithm: auto
  starts: 8
  max_evals: 4000
  seed: 1
