#!/usr/bin/env python3
"""Determinism of sweeps (issue 14 items 1 and 11d).

The README promises results that do not depend on the thread count: a case
is computed from its own inputs only.  Issue 14 found t_conv of a case that
ends while it is being loaded into a lane (a collision at the start, say)
taken from the lane's previous case: three identical --threads 2 runs of the
corner spec below differed in hundreds of values.  This test runs that spec
with 1 and 2 threads, twice each, and asserts that every output is
bit-identical across the four runs and equal to `fpeg run` of the single
case, for the cases that end before a whole cycle (those finished at load time
among them) and a spread of the others.  It fails until the engine resets
a lane's state when it loads a case (the lead's fix of item 1).
"""
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

from fpeg_testlib import FAILS, check

BIN = os.path.abspath(os.environ.get("FPEG_BIN", "build/fpeg"))
TMP = os.environ.get("FPEG_TEST_TMP") or tempfile.mkdtemp(prefix="fpeg_det_")

CORNER = """model: otto
axes:
  mass:     {values: [1 g, 5 kg, 1000 kg]}
  load:     {values: [0, 395, 1000000]}
  stroke:   {values: [3 mm, 35 mm, 300 mm]}
  p_intake: {values: [1 mbar, 1 bar, 1000 bar]}
  eta_comb: {values: [0, 0.5, 1]}
  compression_ratio: {values: [1.0001, 13, 100]}
  c_visc:   {values: [0, 1000]}
"""
AXES = ["mass", "load", "stroke", "p_intake", "eta_comb", "compression_ratio", "c_visc"]



def sweep(threads, name):
    out = os.path.join(TMP, name)
    p = subprocess.run([BIN, "sweep", os.path.join(TMP, "corner.yaml"), "-o", out,
                        "--threads", str(threads), "--force", "-q"],
                       cwd=TMP, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    with h5py.File(out, "r") as f:
        meanings = f["status"].attrs["flag_meanings"]
        meanings = (meanings.decode() if isinstance(meanings, bytes) else str(meanings)).split()
        coords = {a: f[a][()] for a in AXES}
        outs = {k: f[k][()] for k in f if k not in AXES and f[k].ndim == len(AXES)}
    return outs, coords, meanings


def differ(a, b):
    """Cases whose bits differ (a NaN equals only the same NaN)."""
    a8 = np.ascontiguousarray(a).view(np.uint8).reshape(a.shape + (-1,))
    b8 = np.ascontiguousarray(b).view(np.uint8).reshape(b.shape + (-1,))
    return int(np.sum(np.any(a8 != b8, axis=-1)))


def single(coords, idx):
    args = [BIN, "run", "--model", "otto", "--json"]
    for a, i in zip(AXES, idx):
        args += ["--set", "%s=%r" % (a, float(coords[a][i]))]
    p = subprocess.run(args, capture_output=True, text=True, timeout=600)
    try:
        return json.loads(p.stdout), p
    except ValueError:
        return None, p


def main():
    os.makedirs(TMP, exist_ok=True)
    with open(os.path.join(TMP, "corner.yaml"), "w") as f:
        f.write(CORNER)
    runs = [sweep(1, "t1a.h5"), sweep(2, "t2a.h5"), sweep(1, "t1b.h5"), sweep(2, "t2b.h5")]
    ref, coords, meanings = runs[0]
    names = ("1 thread", "2 threads", "1 thread again", "2 threads again")
    for (outs, _, _), name in zip(runs[1:], names[1:]):
        for k in ref:
            n = differ(ref[k], outs[k])
            check(n == 0, "%s: %s differs from 1 thread in %d cases" % (name, k, n))

    # Against `fpeg run` of single cases: the cases that end before a whole
    # cycle (those finished at load time among them; the first 120), and
    # every 23rd of the rest.
    cycles = ref["cycles"]
    shape = cycles.shape
    flat = np.arange(cycles.size)
    at_load = [i for i in flat if not (cycles.flat[i] > 0)]
    others = [i for i in flat if cycles.flat[i] > 0][::23]
    check(len(at_load) > 0, "the corner spec has cases that end at load time")
    compared = 0
    for i in at_load[:120] + others:
        idx = np.unravel_index(i, shape)
        d, p = single(coords, idx)
        status = meanings[int(ref["status"][idx])]
        if d is None:
            check(status == "invalid" and p.returncode == 2,
                  "case %s: fpeg run exit %d %r, sweep status %s" %
                  (idx, p.returncode, p.stderr, status))
            continue
        compared += 1
        check(d["status"] == status, "case %s: status %s vs %s" % (idx, d["status"], status))
        for k, arr in ref.items():
            if k == "status" or k not in d:
                continue
            v = arr[idx]
            want = None if np.isnan(v) else float(v)
            check(d[k] == want or (want is not None and d[k] is not None and
                                   np.float64(d[k]).tobytes() == np.float64(want).tobytes()),
                  "case %s (status %s): %s = %r in the sweep, %r from fpeg run" %
                  (idx, status, k, want, d[k]))
    print("test_determinism: %d cases, %d at load time, %d compared with fpeg run, "
          "%d failed checks" % (cycles.size, len(at_load), compared, len(FAILS)))
    return 1 if len(FAILS) else 0


if __name__ == "__main__":
    sys.exit(main())
