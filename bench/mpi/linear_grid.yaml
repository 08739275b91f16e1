# bench_mpi.sh: a 4-D linear grid of 2,000,000 cases (closed form, ~2 us a
# case): the lead's per-case costs (receive, journal) against cheap compute.
model: linear
axes:
  p_intake: {from: 1.2 bar, to: 2.0 bar, num: 20}
  stroke: {from: 30 mm, to: 36 mm, num: 10}
  load: {from: 200, to: 600, num: 100}
  mass: {from: 4 kg, to: 6 kg, num: 100}
