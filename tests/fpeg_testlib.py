"""Helpers shared by the Python tests (check() and its list of failures for
all of them, tests/mpi/ through mpiutil.py; the rest for test_fault.py,
test_reliability.py, test_determinism.py); not a test itself."""
import os

import h5py
import numpy as np

# A small optimizer run (2 variables, one constraint, 60 evaluations).
OPT_SPEC = """model: otto
parameters: {eta_comb: 0.5}
optimize:
  maximize: power
  variables:
    load:   {from: 100, to: 1000}
    stroke: {from: 20 mm, to: 40 mm}
  constraints:
    gap: {min: 1 mm}
  algorithm: auto
  starts: 2
  max_evals: 60
  seed: 3
"""

# Root attributes that differ between two runs of the same spec.
VOLATILE = {"history", "start_time", "end_time", "threads", "title"}


FAILS = []


def check(cond, msg):
    """Prints a failure and records it in FAILS; returns cond."""
    if not cond:
        FAILS.append(msg)
        print("FAILED:", msg, flush=True)
    return cond


def h5_content(path):
    """Every dataset's bytes and every lasting root attribute of a file, to
    compare two outputs bit for bit."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()].tobytes()
        f.visititems(visit)
        for k, v in f.attrs.items():
            if k not in VOLATILE:
                out["@" + k] = v.tobytes() if isinstance(v, np.ndarray) else v
    return out


def tmp_files(d, prefix=""):
    """Temporary files left in d ("<OUT>.tmp" or "<OUT>.tmp.<pid>.<n>")."""
    return sorted(n for n in os.listdir(d) if n.startswith(prefix) and ".tmp" in n)
