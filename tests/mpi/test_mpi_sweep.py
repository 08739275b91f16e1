"""`mpirun -np N fpeg sweep` (the MPI build; $FPEG_BIN, $FPEG_MPIEXEC):

- a grid (sweeps/fig3.yaml) and a design (sweeps/lhs.yaml) on 2 ranks and
  on 3 (--oversubscribe) are identical to the serial run: every dataset bit
  for bit, every attribute but the run's own (times, history, threads,
  mpi_ranks); mpi_ranks and threads are recorded; every rank ran cases;
  the outputs' chunks were deflated by the workers (FPEG_MPI_STATS=1) and
  are stored byte for byte as the serial run's;
- 2 ranks x 2 threads: identical too;
- kill -9 of rank 1 mid-run: mpirun ends the job, no output, the journal
  stays; the same command with --resume writes the same file as the
  uninterrupted run;
- SIGTERM to every rank (what SLURM's scancel does; mpirun itself passes
  a SIGTERM on but SIGKILLs 1 s later): the slabs in flight finish, rank 0
  prints how to resume (an mpirun line) and exits 143, so does mpirun;
  --resume then completes it, identical.
Runs as root where CI does (OMPI_ALLOW_RUN_AS_ROOT*).  Scratch:
$FPEG_TEST_TMP.
"""
import os
import re
import shlex
import signal
import subprocess
import sys
import time

import h5py

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mpiutil  # noqa: E402
from mpiutil import (BIN, ENV, SRC, check, finish, mpirun,  # noqa: E402
                     rank_pid, same, scratch, serial)

TMP = scratch("/tmp/fpeg_test_mpi_sweep")


def run(cmd):
    return mpiutil.run(cmd, TMP)


def attrs(path):
    with h5py.File(path, "r") as f:
        return {k: f.attrs[k] for k in f.attrs}


def stored_chunks(path):
    """Every chunk of every chunked dataset as stored: (filter mask,
    bytes) by (name, offset)."""
    out = {}
    with h5py.File(path, "r") as f:
        for name, d in f.items():
            if isinstance(d, h5py.Dataset) and d.chunks is not None:
                for i in range(d.id.get_num_chunks()):
                    at = d.id.get_chunk_info(i).chunk_offset
                    mask, data = d.id.read_direct_chunk(at)
                    out[(name, at)] = (mask, bytes(data))
    return out


def journal_records(path):
    try:
        return os.path.getsize(path) > 5000
    except OSError:
        return False


grid = os.path.join(SRC, "sweeps", "fig3.yaml")
design = os.path.join(SRC, "sweeps", "lhs.yaml")
# 37 x 900 linear cases: chunks of 8 x 900 (5 of them: the last has 5 rows,
# the other 3 padding), in two slabs of 32 and 5 rows
edge = os.path.join(TMP, "edge.yaml")
with open(edge, "w") as f:
    f.write("model: linear\naxes:\n"
            "  p_intake: {from: 1.2 bar, to: 2.0 bar, num: 37}\n"
            "  load: {from: 200, to: 600, num: 900}\n")
# 37 x 800: chunks of 10 x 800, one slab of all 37 rows (not a multiple of 10)
edge1 = os.path.join(TMP, "edge1.yaml")
with open(edge1, "w") as f:
    f.write("model: linear\naxes:\n"
            "  p_intake: {from: 1.2 bar, to: 2.0 bar, num: 37}\n"
            "  load: {from: 200, to: 600, num: 800}\n")
for spec, name in ((grid, "grid"), (design, "design"), (edge, "edge"),
                   (edge1, "edge1")):
    ref = serial(spec, os.path.join(TMP, f"{name}_serial.h5"))
    runs = [(2, 1), (3, 1)] + ([(2, 2)] if name == "grid" else [])
    for n, t in runs:
        out = os.path.join(TMP, f"{name}_np{n}_t{t}.h5")
        p = subprocess.run(
            mpirun(n, ["sweep", spec, "-o", out, "--force", "-j", str(t)]),
            capture_output=True, text=True, env=dict(ENV, FPEG_MPI_STATS="1"),
            cwd=TMP, timeout=300)
        if not check(p.returncode == 0,
                     f"{name} -np {n}: rc {p.returncode}: {p.stderr}"):
            continue
        same(f"{name}: {n} ranks x {t} threads vs serial", ref, out)
        # the outputs' chunks were built by the workers, and are stored as
        # HDF5 would have stored them
        check(re.search(r"final write: \d+ slabs, [1-9]\d* chunks .* deflated "
                        r"by the workers", p.stderr),
              f"{name} -np {n}: no chunks deflated by the workers: "
              f"{p.stderr}")
        check(stored_chunks(ref) == stored_chunks(out),
              f"{name} -np {n}: stored chunks differ from serial")
        a = attrs(out)
        check(int(a.get("mpi_ranks", -1)) == n and int(a["threads"]) == t,
              f"{name} -np {n}: mpi_ranks {a.get('mpi_ranks')} threads "
              f"{a.get('threads')}")
        m = re.search(r"(\d+) ranks x (\d+) threads?; cases run by rank: "
                      r"([\d, ]+)", p.stderr)
        if check(m is not None, f"{name} -np {n}: no per-rank line: "
                 f"{p.stderr}"):
            per = [int(x) for x in m.group(3).split(",")]
            check(len(per) == n and all(c > 0 for c in per),
                  f"{name} -np {n}: cases per rank {per}")
            with h5py.File(ref, "r") as f:
                check(sum(per) == f["status"].size,
                      f"{name} -np {n}: {sum(per)} cases run of "
                      f"{f['status'].size}")
    print(f"-- {name}: identical on 2 and 3 ranks", flush=True)

# Faults, on a spec that runs a few seconds.
spec = os.path.join(SRC, "sweeps", "design4d.yaml")
ref = serial(spec, os.path.join(TMP, "d4_serial.h5"))


def start(out):
    for p in (out, out + ".partial"):
        if os.path.exists(p):
            os.remove(p)
    proc = subprocess.Popen(mpirun(3, ["sweep", spec, "-o", out, "-j", "1"]),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=ENV, cwd=TMP)
    t = time.time()
    while proc.poll() is None and time.time() - t < 120:
        if journal_records(out + ".partial"):
            break
        time.sleep(0.01)
    check(proc.poll() is None, "the sweep ended before it could be hit")
    return proc


# kill -9 of rank 1
out = os.path.join(TMP, "killed.h5")
proc = start(out)
pid = rank_pid(proc.pid, 1)
if check(pid is not None, "no rank 1 found under mpirun"):
    os.kill(pid, signal.SIGKILL)
so, se = proc.communicate(timeout=120)
check(proc.returncode != 0, f"kill -9 of rank 1: mpirun exit {proc.returncode}")
check(not os.path.exists(out), "an output after kill -9")
check(os.path.exists(out + ".partial"), "no journal after kill -9")
p = run(mpirun(3, ["sweep", spec, "-o", out, "--resume", "-j", "1"]))
if check(p.returncode == 0, f"resume after kill -9: {p.stderr}"):
    check(re.search(r"resuming .*: [1-9]\d* of 21609 cases done", p.stderr),
          f"resume note: {p.stderr}")
    same("kill -9 of rank 1, then --resume", ref, out)
    check(not os.path.exists(out + ".partial"), "journal left after resume")
print("-- kill -9 and resume", flush=True)

# SIGTERM to every rank
out = os.path.join(TMP, "term.h5")
proc = start(out)
pids = [rank_pid(proc.pid, r) for r in range(3)]
check(None not in pids, f"ranks under mpirun: {pids}")
for pid in pids:
    if pid is not None:
        os.kill(pid, signal.SIGTERM)
so, se = proc.communicate(timeout=120)
check(proc.returncode == 143, f"SIGTERM: mpirun exit {proc.returncode}")
m = re.search(r"interrupted after (\d+) of (\d+) cases; resume with: (.*)", se)
if check(m is not None, f"SIGTERM: no resume message: {se}"):
    check(0 < int(m.group(1)) < int(m.group(2)), f"SIGTERM: {m.group(0)}")
    cmd = shlex.split(m.group(3))
    check(cmd[:4] == [os.path.basename(cmd[0]), "-np", "3", "fpeg"]
          and cmd[4:] == ["sweep", spec, "-o", out, "--resume"],
          f"resume command {cmd}")
    check(not os.path.exists(out), "an output after SIGTERM")
    p = run(mpirun(3, cmd[4:] + ["-j", "1"]))
    if check(p.returncode == 0, f"resume after SIGTERM: {p.stderr}"):
        check(f"resuming '{out}': {m.group(1)} of 21609 cases done"
              in p.stderr, f"resume note: {p.stderr}")
        same("SIGTERM, then --resume", ref, out)
print("-- SIGTERM and resume", flush=True)

finish()
