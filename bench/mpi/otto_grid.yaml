# bench_mpi.sh: fig3.yaml's otto map at a finer grid and three loads,
# 100 x 60 x 50 = 300,000 cases, most converging (~10 s a thread here).
model: otto
parameters:
  eta_comb: 0.5
axes:
  p_intake: {from: 1.2 bar, to: 2.0 bar, num: 100}
  stroke:   {from: 30 mm,   to: 36 mm,   num: 60}
  load:     {from: 300, to: 500, num: 50}
