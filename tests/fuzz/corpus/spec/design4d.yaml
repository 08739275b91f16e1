# design4d.yaml: a four-dimensional design-space grid around the prototype.
#
# What it answers: which combinations of boost, stroke, moving mass and
# generator load give a running engine (status ok, no collision), and how
# frequency, power and efficiency trade off across them.  It is the large
# sweep the lane engine exists for: 21 x 21 x 7 x 7 = 21,609 cases.
#
# The ranges bracket the paper's prototype (MODEL.md "Geometry and charge":
# 1 atm, 35 mm, 5 kg, 395 N s/m) on every side.  Some corners collide or
# stall; those cases carry their status in the output, they do not stop the
# sweep.
#
# Run it:
#   fpeg sweep check sweeps/design4d.yaml   # validate and print the plan
#   fpeg sweep sweeps/design4d.yaml         # writes design4d.h5
# Plot it (two axes at a time; fix the others with --select):
#   postproc/fpeg-plot map design4d.h5 --var power --x p_intake --y stroke --select mass=5kg load=400
#   postproc/fpeg-plot map design4d.h5 --var f --x mass --y load --select p_intake=1.5bar stroke=35mm
#   postproc/fpeg-plot summary design4d.h5      # statuses and ranges

title: "4-D design grid: p_intake x stroke x mass x load"
model: otto

parameters:
  eta_comb: 0.5

axes:                                   # last axis fastest
  p_intake: {from: 1 bar,  to: 2 bar,  num: 21}   # 0.05 bar steps
  stroke:   {from: 30 mm,  to: 40 mm,  num: 21}   # 0.5 mm steps
  mass:     {from: 3 kg,   to: 8 kg,   num: 7}
  load:     {from: 200,    to: 800,    num: 7}    # N s/m (SI, no unit needed)

output: design4d.h5
