"""`mpirun -np N fpeg optimize` (the MPI build): the global Sobol' sample
and the local searches run over every rank; on 2 ranks and on 3
(--oversubscribe) the answer (--json, every key but the wall time and the
output path) and the file (every dataset and attribute but the run's own) are
identical to the serial run for the same seed, and every rank ran sample
cases and searches (FPEG_MPI_STATS=1).  Specs: the prototype's (auto) for two
seeds, so the sample is not one lucky draw; a budget that makes auto continue
two searches in a second stage (both stages over the ranks); a multistart
of LN_BOBYQA and one of AUGLAG+LN_SBPLX (no sample: searches only).
Then searches that never converge on 2 ranks: max_time ends them (stop
reason max_time, exit 0, the file written), and so does SIGTERM to mpirun
(stop reason interrupted, the file written).
Scratch: $FPEG_TEST_TMP.
"""
import json
import os
import re
import signal
import subprocess
import sys
import time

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

# Searches far longer than the test waits (the lossy problem of
# bench/mpi/optimize_losses.yaml at 8,192 steps a cycle, 32 LN_COBYLA starts
# to xtol_rel 1e-300: minutes of work): on 2 ranks, max_time and SIGTERM
# stop every rank's searches.
losses = open(os.path.join(SRC, "bench", "mpi",
                           "optimize_losses.yaml")).read()
endless = re.sub(r"(?m)^  algorithm: .*$", "  algorithm: LN_COBYLA", losses)
endless = re.sub(r"(?m)^  starts: .*$", "  starts: 32\n  xtol_rel: 1e-300",
                 endless)
endless = re.sub(r"(?m)^  max_evals: .*$", "  max_evals: 10000000", endless)
endless += "integrator: {steps_per_cycle: 8192}\n"
spec = os.path.join(TMP, "endless.yaml")
with open(spec, "w") as f:
    f.write(endless)
out = os.path.join(TMP, "endless_time.h5")
with open(spec.replace(".yaml", "_time.yaml"), "w") as f:
    f.write(endless.replace("optimize:\n", "optimize:\n  max_time: 2 s\n", 1))
p = subprocess.run(mpirun(2, ["optimize", spec.replace(".yaml", "_time.yaml"),
                              "-o", out, "--force", "--json", "-T", "1"]),
                   capture_output=True, text=True, env=ENV, cwd=TMP,
                   timeout=300)
if check(p.returncode == 0, f"max_time on 2 ranks: rc {p.returncode}: "
         f"{p.stderr[-500:]}"):
    ans = json.loads(p.stdout)
    check(ans["stop_reason"] == "max_time" and os.path.exists(out),
          f"max_time on 2 ranks: stop {ans['stop_reason']}")
    _, per = per_rank(p.stderr, "search stages; searches", 2, "max_time")
    check(len(per) == 2 and all(c > 0 for c in per),
          f"max_time on 2 ranks: searches per rank {per}")
    print("-- max_time stops the searches on 2 ranks", flush=True)

# SIGTERM to every rank (what scancel and a SLURM time limit do; mpirun
# itself gives its ranks 1 s before a SIGKILL) in the searches: every rank
# stops its searches, rank 0 writes.
out = os.path.join(TMP, "endless_term.h5")
proc = subprocess.Popen(mpirun(2, ["optimize", spec, "-o", out, "--force",
                                   "--json", "-T", "1"]),
                        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                        text=True, env=ENV, cwd=TMP)


def catches_sigterm(pid):
    """Whether process pid has installed its SIGTERM handler (SigCgt)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("SigCgt:"):
                    return int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1
    except OSError:
        pass
    return 0


# Both ranks running, their handlers in place (however slowly MPI started
# on a loaded machine), then a second into the searches.
ranks = []
for _ in range(1200):
    if proc.poll() is not None:
        break
    ranks = subprocess.run(["pgrep", "-P", str(proc.pid)],
                           capture_output=True, text=True).stdout.split()
    if len(ranks) == 2 and all(catches_sigterm(p) for p in ranks):
        break
    time.sleep(0.1)
time.sleep(1)
still = proc.poll() is None
check(still, "the endless search ended by itself")
check(len(ranks) == 2, f"ranks under mpirun: {ranks}")
for pid in ranks:
    os.kill(int(pid), signal.SIGTERM)
so, se = proc.communicate(timeout=120)
if check(os.path.exists(out), f"SIGTERM on 2 ranks: no file; rc "
         f"{proc.returncode}: {se[-500:]}"):
    ans = json.loads(so)
    check(ans["stop_reason"] == "interrupted",
          f"SIGTERM on 2 ranks: stop {ans['stop_reason']}")
    print("-- SIGTERM stops the searches on 2 ranks", flush=True)

finish()
