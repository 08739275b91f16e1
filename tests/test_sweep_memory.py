"""Sweeps larger than memory: `fpeg sweep` keeps no per-case results in
memory (they go to the journal and are read back in slabs for the HDF5
file), so its peak resident set does not grow with the case count.

- a 1,000,000-case `linear` grid peaks within 16 MiB of a 100,000-case one
  (before, every case held a ~220-byte result: +190 MiB);
- the 1M-case file is complete (every status set, none invalid);
- SIGTERM part-way, then --resume (journal read back in two runs of
  records): the same file, every variable bit for bit, as uninterrupted.
Peak RSS is each child's own (os.wait4).  Scratch: $FPEG_TEST_TMP.
"""
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
from fpeg_testlib import FAILS, check


BIN = os.environ["FPEG_BIN"]
TMP = os.environ.get("FPEG_TEST_TMP", "/tmp/fpeg_sweep_memory")
os.makedirs(TMP, exist_ok=True)


def spec(n_mass):
    path = os.path.join(TMP, f"lin{n_mass}.yaml")
    with open(path, "w") as f:
        f.write("model: linear\n"
                "axes:\n"
                "  p_intake: {from: 1.2 bar, to: 2.0 bar, num: 10}\n"
                "  stroke: {from: 30 mm, to: 36 mm, num: 10}\n"
                "  load: {from: 200, to: 600, num: 10}\n"
                f"  mass: {{from: 4 kg, to: 6 kg, num: {n_mass}}}\n")
    return path


def run(args):
    """(exit status, peak RSS in KiB) of one fpeg run."""
    p = subprocess.Popen([BIN] + args, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE)
    _, status, ru = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    err = p.stderr.read().decode()
    p.stderr.close()
    check(p.returncode == 0, f"fpeg {' '.join(args)}: exit {p.returncode}: {err}")
    return p.returncode, ru.ru_maxrss


small, large = spec(100), spec(1000)
out_s, out_l = os.path.join(TMP, "small.h5"), os.path.join(TMP, "large.h5")
_, rss_s = run(["sweep", small, "-o", out_s, "--force", "-q", "-T", "2"])
_, rss_l = run(["sweep", large, "-o", out_l, "--force", "-q", "-T", "2"])
print(f"peak RSS: 100k cases {rss_s / 1024:.1f} MiB, "
      f"1M cases {rss_l / 1024:.1f} MiB")
check(rss_l - rss_s < 16 * 1024,
      f"peak RSS grows with the case count: {rss_s} KiB for 100k cases, "
      f"{rss_l} KiB for 1M")

with h5py.File(out_l, "r") as f:
    st = f["status"][()]
    check(st.shape == (10, 10, 10, 1000), f"status shape {st.shape}")
    check(np.all(st >= 0), "a case without a status")
    check(not np.any(st == 4), "invalid cases in a valid grid")
    ref = {k: f[k][()] for k in f if isinstance(f[k], h5py.Dataset)}

# Interrupted part-way (SIGTERM after the journal has some records), then
# resumed: the same variables bit for bit.
out_r = os.path.join(TMP, "resumed.h5")
journal = out_r + ".partial"
for p in (out_r, journal):
    if os.path.exists(p):
        os.remove(p)
p = subprocess.Popen([BIN, "sweep", large, "-o", out_r, "-q", "-T", "2"],
                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
t0 = time.time()
while p.poll() is None and time.time() - t0 < 120:
    if os.path.exists(journal) and os.path.getsize(journal) > 20_000_000:
        p.send_signal(signal.SIGTERM)
        break
    time.sleep(0.02)
err = p.communicate()[1].decode()
if check(p.returncode == 143, f"SIGTERM: exit {p.returncode}: {err}"):
    check("--resume" in err, f"no resume hint: {err}")
    run(["sweep", large, "-o", out_r, "--resume", "-q", "-T", "1"])
    with h5py.File(out_r, "r") as f:
        for k, v in ref.items():
            check(k in f and f[k][()].tobytes() == v.tobytes(),
                  f"resumed: '{k}' differs from the uninterrupted run")

for p in (out_s, out_l, out_r):
    if os.path.exists(p):
        os.remove(p)
if FAILS:
    print(f"{len(FAILS)} checks failed")
    sys.exit(1)
print("all checks passed")
