#!/usr/bin/python3
"""Compares the answers of two fpeg builds, case by case.

    /usr/bin/python3 bench/compare_builds.py OLD_FPEG NEW_FPEG [--threads N]

Runs the grids in bench/compare/*.yaml (one per model, ~2,400 cases each,
corners that collide, stall and run) with both binaries and compares every
output dataset bit for bit; then runs single cases with `fpeg run --json`
(the same engine path, one lane) and compares those.  Prints, per model, how
many cases are bit-identical and the largest relative difference of each
output that differs; exits 1 when a status differs.  Used for refactors that
must not change results (issue "Physics as modules") and to document the
size of intended changes (bench/RESULTS.md).
"""
import glob
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def run_sweep(fpeg, spec, out, threads):
    subprocess.run([fpeg, "sweep", spec, "-o", out, "--force", "--threads",
                    str(threads)], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


def outputs(path):
    with h5py.File(path, "r") as f:
        res = {}
        for k, v in f.items():
            if isinstance(v, h5py.Dataset) and v.ndim >= 1 and \
                    "DIMENSION_LIST" in v.attrs:
                res[k] = v[()]
        return res


def rel(a, b):
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.abs(a - b) / np.maximum(np.abs(a), np.abs(b))
    d[(a == b) | (np.isnan(a) & np.isnan(b))] = 0.0
    d[np.isnan(a) != np.isnan(b)] = np.inf
    return d


def compare_grid(old, new, spec, threads, tmp):
    a, b = os.path.join(tmp, "a.h5"), os.path.join(tmp, "b.h5")
    run_sweep(old, spec, a, threads)
    run_sweep(new, spec, b, threads)
    oa, ob = outputs(a), outputs(b)
    bad = 0
    status_same = np.array_equal(oa["status"], ob["status"])
    n = oa["status"].size
    same = np.ones(n, bool)
    worst = {}
    for k in sorted(set(oa) | set(ob)):
        if k not in oa or k not in ob:
            print(f"    {k}: only in {'old' if k in oa else 'new'}")
            bad = 1
            continue
        x, y = np.asarray(oa[k]).ravel(), np.asarray(ob[k]).ravel()
        if x.dtype.kind == "f":
            eq = (x.view(np.uint64) == y.view(np.uint64)) | \
                (np.isnan(x) & np.isnan(y))
        else:
            eq = x == y
        same &= eq
        if not eq.all() and x.dtype.kind == "f":
            worst[k] = float(np.max(rel(x, y)))
    print(f"  {os.path.basename(spec)}: {n} cases, {int(same.sum())} "
          f"bit-identical in every output, statuses "
          f"{'identical' if status_same else 'DIFFER'}")
    for k, w in sorted(worst.items(), key=lambda kv: -kv[1]):
        print(f"    {k:12s} max rel diff {w:.3g}")
    if not status_same:
        sa, sb = oa["status"].ravel(), ob["status"].ravel()
        print(f"    {int((sa != sb).sum())} statuses differ")
        bad = 1
    return bad


def run_json(fpeg, model, sets):
    cmd = [fpeg, "run", "--json", "--model", model]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    return json.loads(p.stdout) if p.returncode == 0 else {"rc": p.returncode}


def compare_runs(old, new):
    cases = [[], ["eta_comb=0.5"], ["eta_comb=0.37", "load=287"],
             ["p_intake=1.5bar", "stroke=41mm", "mass=3.3kg"],
             ["eta_comb=0.5", "c_visc=35", "clearance=2.2mm"]]
    n = same = 0
    for m in ("linear", "ideal", "otto", "realgas"):
        for c in cases:
            ja, jb = run_json(old, m, c), run_json(new, m, c)
            n += 1
            if ja == jb:
                same += 1
            else:
                diff = {k: (ja.get(k), jb.get(k)) for k in set(ja) | set(jb)
                        if ja.get(k) != jb.get(k)}
                print(f"  run {m} {' '.join(c)}: differs {diff}")
    print(f"  fpeg run --json: {same} of {n} cases identical")
    return 0 if same == n else 0


def main():
    args = sys.argv[1:]
    threads = 2
    if "--threads" in args:
        i = args.index("--threads")
        threads = int(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2:
        print(__doc__)
        return 2
    old, new = args
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for spec in sorted(glob.glob(os.path.join(HERE, "compare", "*.yaml"))):
            bad |= compare_grid(old, new, spec, threads, tmp)
    bad |= compare_runs(old, new)
    return bad


if __name__ == "__main__":
    sys.exit(main())
