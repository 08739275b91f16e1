# fig3.yaml: the paper's Fig. 3, the natural-frequency map of the FPEG.
#
# What it answers: how the engine's resonance frequency moves with intake
# pressure (boost) and stroke, the two "healthy" knobs of the paper's
# section 4: p_intake 1.2 to 2.0 bar (the paper's "KPa" is a typo, see
# MODEL.md's errata) and stroke 30 to 36 mm, everything else at the
# prototype of MODEL.md (bore 52.5 mm, mass 5 kg, load 395 N s/m, ...).
#
# Two frequencies come out of every case:
#   f_n  the linearised natural frequency, closed form, MODEL.md "linear";
#        this is the map the paper draws as Fig. 3.
#   f    the limit-cycle frequency the otto model actually settles at after
#        simulating the case to convergence; compare the two maps to see
#        where the linear picture holds.
# The simulated cases also report power, efficiency, amplitude, gap, ...
# Combustion efficiency 0.5: MODEL.md's errata note that the nonlinear
# models need about half the fuel energy to reach the paper's 20.6 Hz
# (20.8 Hz measured) for the prototype.
#
# Run it:
#   fpeg sweep check sweeps/fig3.yaml    # validate, print the plan, run nothing
#   fpeg sweep sweeps/fig3.yaml          # 41 x 31 = 1271 cases into fig3.h5
#   fpeg sweep sweeps/fig3.yaml -o /tmp/f.h5   # -o overrides output: below
# Plot it:
#   postproc/fpeg-plot map fig3.h5                 # f_n over p_intake x stroke
#   postproc/fpeg-plot map fig3.h5 --var f         # the simulated frequency
#   postproc/fpeg-plot map fig3.h5 --var power
#
# Values take units (bar, kPa, mm, kg, degC, ...); a bare number is SI.

title: "Fig. 3: natural frequency over intake pressure and stroke"
model: otto                 # linear | ideal | otto | realgas (MODEL.md "Models")

parameters:                 # fixed for every case; the rest keep MODEL.md defaults
  eta_comb: 0.5             # half the fuel energy is released

axes:                       # a full grid, C order: the last axis runs fastest
  p_intake: {from: 1.2 bar, to: 2.0 bar, num: 41}   # 0.02 bar steps
  stroke:   {from: 30 mm,   to: 36 mm,   num: 31}   # 0.2 mm steps

# integrator: left at the `fpeg run` defaults (steps_per_cycle 256, scaled up
# with the achieved compression ratio; rtol 1e-10)

output: fig3.h5
