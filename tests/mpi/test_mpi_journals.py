"""Journals per rank (issue 12): under `mpirun -np N fpeg sweep` each worker
rank K journals its own slabs to OUT.h5.partial.rK and rank 0 keeps
OUT.h5.partial; a resume reads them all.

- while the job runs every worker's journal holds records;
- kill -9 of a worker mid-run, then --resume on another rank count (3 ranks
  killed, 2 resume: rank 2's journal has no writer then): every case of
  every journal is taken over (the resume note's count is the sum of their
  records), the file is identical to the serial run's, no journal is left;
- a serial `fpeg sweep --resume` of an MPI journal set: the same; also
  after a run killed on 2 ranks was resumed on 3 (rank 1 appending to its
  journal, rank 2 starting one) and killed again;
- a torn tail in one per-rank journal (its last record cut short): that
  record is dropped and recomputed, the note names the torn bytes, the file
  is identical;
- --force clears stale per-rank journals: a killed run of another spec into
  the same output, then a --force run on 3 ranks (whose rank 1 would refuse
  a journal of another spec) is identical to that spec's serial run.
Scratch: $FPEG_TEST_TMP.
"""
import glob
import os
import re
import signal
import struct
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mpiutil  # noqa: E402
from mpiutil import (BIN, ENV, SRC, check, finish, mpirun,  # noqa: E402
                     rank_pid, same, scratch, serial)

TMP = scratch("/tmp/fpeg_test_mpi_journals")

# design4d.yaml at twice the points on its first two axes: 86,436 cases,
# long enough on 3 ranks to be hit mid-run.
text = open(os.path.join(SRC, "sweeps", "design4d.yaml")).read()
text = text.replace("num: 21}", "num: 42}")
assert text.count("num: 42}") == 2
SPEC = os.path.join(TMP, "d4x4.yaml")
with open(SPEC, "w") as f:
    f.write(text)
NCASES = 42 * 42 * 7 * 7


def run(cmd):
    return mpiutil.run(cmd, TMP)


def journals(out):
    return sorted(glob.glob(glob.escape(out) + ".partial*"))


def records(path):
    """Whole records in a journal: (size - header) / record size, from the
    header's own lengths (journal.c: magic, version, byte-order mark, header
    size, record size)."""
    with open(path, "rb") as f:
        head = f.read(24)
    hsize, rsize = struct.unpack("=II", head[16:24])
    return max(0, os.path.getsize(path) - hsize) // rsize


def clear(out):
    for p in [out] + journals(out):
        if os.path.exists(p):
            os.remove(p)


def count(p):
    try:
        return records(p)
    except (OSError, struct.error):
        return 0


def killed(out, spec=SPEC, n=3, victim=1, resume=False):
    """Starts spec on n ranks (with --resume: continuing the journals
    there), waits until every rank's journal holds records it wrote, kill
    -9s rank victim; returns {journal: records}."""
    if not resume:
        clear(out)
    want = [out + ".partial"] + [f"{out}.partial.r{k}" for k in range(1, n)]
    before = {p: count(p) for p in want}
    proc = subprocess.Popen(mpirun(n, ["sweep", spec, "-o", out, "-T", "1"] +
                                   (["--resume"] if resume else [])),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=ENV, cwd=TMP)
    t = time.time()
    while proc.poll() is None and time.time() - t < 120:
        if all(count(p) > before[p] for p in want):
            break
        time.sleep(0.005)
    pid = rank_pid(proc.pid, victim)
    alive = proc.poll() is None
    check(alive, "the sweep ended before it could be hit")
    if check(pid is not None, f"no rank {victim} under mpirun") and alive:
        os.kill(pid, signal.SIGKILL)
    proc.communicate(timeout=120)
    check(proc.returncode != 0, f"kill -9: mpirun exit {proc.returncode}")
    check(not os.path.exists(out), "an output after kill -9")
    have = {p: records(p) for p in journals(out)}
    check(all(p in have and have[p] > 0 for p in want),
          f"journals after kill -9: {have}, want records in all of {want}")
    return have


def resumed(what, out, cmd, have, torn=0):
    p = run(cmd)
    if not check(p.returncode == 0, f"{what}: rc {p.returncode}: {p.stderr}"):
        return
    m = re.search(r"resuming .*: (\d+) of (\d+) cases done", p.stderr)
    if check(m is not None, f"{what}: no resume note: {p.stderr}"):
        check(int(m.group(1)) == sum(have.values()) and
              int(m.group(2)) == NCASES,
              f"{what}: {m.group(0)}; the journals held {have}")
    if torn:
        check(f"ignored {torn} bytes of a torn" in p.stderr,
              f"{what}: no torn-tail note for {torn} bytes: {p.stderr}")
    same(what, ref, out)
    check(not journals(out), f"{what}: journals left: {journals(out)}")


ref = serial(SPEC, os.path.join(TMP, "ref.h5"))

# kill -9 of a worker on 3 ranks, resume on 2
out = os.path.join(TMP, "k.h5")
have = killed(out, victim=2)
resumed("3 ranks, kill -9 of rank 2, --resume on 2 ranks", out,
        mpirun(2, ["sweep", SPEC, "-o", out, "--resume", "-T", "1"]), have)
print("-- kill -9, resume on another rank count", flush=True)

# a serial resume of an MPI journal set
have = killed(out, victim=1)
resumed("3 ranks, kill -9 of rank 1, serial --resume", out,
        [BIN, "sweep", SPEC, "-o", out, "--resume", "-T", "1"], have)
print("-- serial resume of an MPI journal set", flush=True)

# killed on 2 ranks, resumed on 3 and killed again (rank 1 appends to the
# journal it left, rank 2 starts one), then resumed serially
have = killed(out, n=2, victim=1)
have = killed(out, n=3, victim=2, resume=True)
resumed("2 ranks killed, 3 ranks resumed and killed, serial --resume", out,
        [BIN, "sweep", SPEC, "-o", out, "--resume", "-T", "1"], have)
print("-- killed twice, resumed on more ranks, then serially", flush=True)

# a torn tail in one per-rank journal: its last record cut short
have = killed(out, victim=1)
r1 = out + ".partial.r1"
size = os.path.getsize(r1)
os.truncate(r1, size - 100)
have[r1] -= 1
with open(r1, "rb") as f:
    rsize = struct.unpack("=I", f.read(24)[20:24])[0]
resumed("a torn per-rank journal tail, --resume on 3 ranks", out,
        mpirun(3, ["sweep", SPEC, "-o", out, "--resume", "-T", "1"]), have,
        torn=rsize - 100)
print("-- torn per-rank tail dropped and recomputed", flush=True)

# --force clears stale per-rank journals (of another spec here)
killed(out, victim=1)
other = os.path.join(SRC, "sweeps", "fig3.yaml")
oref = serial(other, os.path.join(TMP, "fig3_ref.h5"))
p = run(mpirun(3, ["sweep", other, "-o", out, "--force", "-T", "1"]))
if check(p.returncode == 0, f"--force over stale journals: {p.stderr}"):
    same("--force over another spec's per-rank journals", oref, out)
    check(not journals(out), f"--force: journals left: {journals(out)}")
print("-- --force clears stale per-rank journals", flush=True)

finish()
