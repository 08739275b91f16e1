"""`mpirun -np N fpeg optimize` (the MPI build): the global Sobol' sample
runs over every rank, the local searches on rank 0; on 2 ranks and on 3
(--oversubscribe) the answer (--json, every key but the wall time and the
output path) and the file (every dataset and attribute but the run's own) are
identical to the serial run for the same seed, and every rank ran sample
cases (FPEG_MPI_STATS=1).  Also for a second seed, so the sample is not one
lucky draw.  Scratch: $FPEG_TEST_TMP.
"""
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import h5same  # noqa: E402
from mpiutil import BIN, ENV, SRC, check, finish, mpirun, scratch  # noqa: E402

TMP = scratch("/tmp/fpeg_test_mpi_optimize")
ENV = dict(ENV, FPEG_MPI_STATS="1")

base = open(os.path.join(SRC, "sweeps", "optimize_prototype.yaml")).read()
for seed in (None, 7):
    text = base if seed is None else re.sub(r"(?m)^(\s*seed:\s*)\d+",
                                            rf"\g<1>{seed}", base)
    if seed is not None and text == base:
        text = base.replace("optimize:\n", f"optimize:\n  seed: {seed}\n", 1)
    spec = os.path.join(TMP, f"opt_{seed}.yaml")
    with open(spec, "w") as f:
        f.write(text)
    runs = {}
    for n in (1, 2, 3):
        out = os.path.join(TMP, f"opt_{seed}_np{n}.h5")
        args = ["optimize", spec, "-o", out, "--force", "--json"]
        cmd = mpirun(n, args) if n > 1 else [BIN] + args
        p = subprocess.run(cmd, capture_output=True, text=True, env=ENV,
                           cwd=TMP, timeout=300)
        if not check(p.returncode == 0,
                     f"seed {seed} -np {n}: rc {p.returncode}: {p.stderr}"):
            continue
        ans = json.loads(p.stdout)
        for k in ("wall_s", "output"):
            ans.pop(k, None)
        runs[n] = (ans, out)
        if n > 1:
            m = re.search(r"(\d+) sample batches; cases run by rank: "
                          r"([\d, ]+)", p.stderr)
            if check(m is not None, f"seed {seed} -np {n}: no stats: "
                     f"{p.stderr}"):
                per = [int(x) for x in m.group(2).split(",")]
                check(len(per) == n and all(c > 0 for c in per),
                      f"seed {seed} -np {n}: sample cases per rank {per}")
    if 1 in runs:
        for n in (2, 3):
            if n in runs:
                check(runs[n][0] == runs[1][0],
                      f"seed {seed}: {n} ranks answer differently")
                diff = h5same.differences(runs[1][1], runs[n][1])
                check(not diff, f"seed {seed}: {n} ranks' file: {diff}")
    print(f"-- seed {seed}: identical on 1, 2 and 3 ranks", flush=True)

finish()
