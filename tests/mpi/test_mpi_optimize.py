"""`mpirun -np N fpeg optimize` (the MPI build): the global Sobol' sample
and the local searches run over every rank; on 2 ranks and on 3
(--oversubscribe) the answer (--json, every key but the wall time and the
output path) and the file (every dataset and attribute but the run's own) are
identical to the serial run for the same seed, and every rank ran sample
cases and searches (FPEG_MPI_STATS=1).  Specs: the prototype's (auto) for two
seeds, so the sample is not one lucky draw; a budget that makes auto continue
two searches in a second stage (both stages over the ranks); a multistart
of LN_BOBYQA and one of AUGLAG+LN_SBPLX (no sample: searches only).
Scratch: $FPEG_TEST_TMP.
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


def variant(seed=None, **subs):
    text = base
    if seed is not None:
        text = re.sub(r"(?m)^(\s*seed:\s*)\d+", rf"\g<1>{seed}", text)
    for key, value in subs.items():
        text, n = re.subn(rf"(?m)^(\s*{key}:\s*)\S+", rf"\g<1>{value}", text)
        assert n == 1, key
    return text


# name: (spec text, sample expected, search stages expected at least)
SPECS = {
    "auto_seed1": (variant(), True, 1),
    "auto_seed7": (variant(seed=7), True, 1),
    "auto_continued": (variant(max_evals=1500), True, 2),
    "bobyqa": (variant(algorithm="LN_BOBYQA", max_evals=900), False, 1),
    "auglag": (variant(algorithm="AUGLAG+LN_SBPLX", max_evals=900), False, 1),
}


def per_rank(stderr, what, n, name):
    m = re.search(rf"(\d+) {what} run by rank: ([\d, ]+)", stderr)
    if not check(m is not None, f"{name} -np {n}: no '{what}' stats: "
                 f"{stderr}"):
        return 0, []
    return int(m.group(1)), [int(x) for x in m.group(2).split(",")]


for name, (text, sample, stages) in SPECS.items():
    spec = os.path.join(TMP, f"{name}.yaml")
    with open(spec, "w") as f:
        f.write(text)
    runs = {}
    for n in (1, 2, 3):
        out = os.path.join(TMP, f"{name}_np{n}.h5")
        args = ["optimize", spec, "-o", out, "--force", "--json"]
        cmd = mpirun(n, args + ["-T", "1"]) if n > 1 else [BIN] + args
        p = subprocess.run(cmd, capture_output=True, text=True, env=ENV,
                           cwd=TMP, timeout=300)
        if not check(p.returncode == 0,
                     f"{name} -np {n}: rc {p.returncode}: {p.stderr}"):
            continue
        ans = json.loads(p.stdout)
        for k in ("wall_s", "output"):
            ans.pop(k, None)
        runs[n] = (ans, out)
        if n == 1:
            continue
        if sample:
            _, per = per_rank(p.stderr, "sample batches; cases", n, name)
            check(len(per) == n and all(c > 0 for c in per),
                  f"{name} -np {n}: sample cases per rank {per}")
        got, per = per_rank(p.stderr, "search stages; searches", n, name)
        check(got >= stages, f"{name} -np {n}: {got} search stages, "
              f"expected {stages} or more")
        check(len(per) == n and all(c > 0 for c in per)
              and sum(per) >= ans["starts"],
              f"{name} -np {n}: searches per rank {per}, "
              f"{ans['starts']} starts")
    if 1 in runs:
        for n in (2, 3):
            if n in runs:
                check(runs[n][0] == runs[1][0],
                      f"{name}: {n} ranks answer differently")
                diff = h5same.differences(runs[1][1], runs[n][1])
                check(not diff, f"{name}: {n} ranks' file: {diff}")
    print(f"-- {name}: identical on 1, 2 and 3 ranks", flush=True)

finish()
