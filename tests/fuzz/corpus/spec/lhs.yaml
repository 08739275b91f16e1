# lhs.yaml: a Latin-hypercube design over six parameters.
#
# What it answers: the same question as design4d.yaml (where does the engine
# run, and how well) over more dimensions than a grid can afford.  A full
# grid with 7 points per axis in six dimensions would be 117,649 cases; a
# Latin hypercube spreads 2000 cases so that each parameter's range is cut
# into 2000 equal strata and every stratum holds exactly one case.  Good for
# sensitivity studies, response surfaces and scatter plots.
#
# The design is deterministic: the same seed gives the same 2000 cases on
# every machine.  Change the seed for an independent replicate.  Other kinds:
#   kind: sobol   (a low-discrepancy sequence, up to 40 parameters)
#   kind: random  (independent uniform samples)
#
# Run it:
#   fpeg sweep check sweeps/lhs.yaml       # validate and print the plan
#   fpeg sweep sweeps/lhs.yaml             # writes lhs.h5
# Plot it (a design has no grid, so map draws scattered cases):
#   postproc/fpeg-plot map lhs.h5 --var power --x stroke --y load
#   postproc/fpeg-plot summary lhs.h5

title: "Latin hypercube: bore, stroke, mass, load, p_intake, eta_comb"
model: otto

design:
  kind: lhs              # lhs | sobol | random
  samples: 2000
  seed: 2016             # any whole number; Jia et al.'s year
  ranges:                # each {from, to}, from < to, units allowed
    bore:     {from: 45 mm,   to: 60 mm}
    stroke:   {from: 30 mm,   to: 40 mm}
    mass:     {from: 3 kg,    to: 8 kg}
    load:     {from: 200,     to: 800}      # N s/m
    p_intake: {from: 1 bar,   to: 2 bar}
    eta_comb: {from: 0.3,     to: 1.0}

output: lhs.h5
