# cases.yaml: a list of designs from a CSV file (sweeps/cases_example.csv).
#
# What it answers: how a handful of hand-picked designs compare (the
# prototype and five variations), when neither a grid nor a sampled design
# fits: designs from a catalogue, a spreadsheet, or another program.
#
# The CSV's header names the varied parameters; every row is one case.  Its
# values take units as the rest of a spec does: a header unit "stroke [mm]"
# for the column's bare numbers, or a unit on the value itself ("3.2 cm"),
# which wins; a bare number without either is SI.  The path is relative to
# this file.  Parameters the file does not name come from `parameters:` below,
# then MODEL.md's defaults; a parameter may not be both.
#
# Run it:
#   fpeg sweep check sweeps/cases.yaml     # validate and print the plan
#   fpeg sweep sweeps/cases.yaml           # writes cases.h5 (dimension `case`)
#   postproc/fpeg-plot summary cases.h5

title: "Six hand-picked designs from a CSV file"
model: otto

parameters:
  eta_comb: 0.5            # half the fuel energy (the prototype collides at 1)

cases: cases_example.csv
