"""fpeg optimize through the binary ($FPEG_BIN): the shipped prototype spec
(constraints met, activity reported right, the HDF5 file opened by xarray
with its `eval` dimension and the `best` groups matching the JSON), exit
statuses (infeasible 1, bad specs 2 with FILE:LINE:COLUMN, an existing file
without --force 2), the default output name, the thread count not changing
the answer, and SIGINT / max_time stopping cleanly with the best so far.
"""
import glob
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import warnings

import h5py
import numpy as np
import xarray as xr
import h5netcdf  # noqa: F401  (imported outside the warnings filter)
from fpeg_testlib import FAILS, check

BIN = os.environ.get("FPEG_BIN", "fpeg")
SRC = os.environ.get("FPEG_SOURCE_DIR",
                     os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TMP = os.environ.get("FPEG_TEST_TMP") or tempfile.mkdtemp(prefix="fpeg_opt_")
os.makedirs(TMP, exist_ok=True)


def fpeg(*args, cwd=TMP, timeout=120):
    return subprocess.run([BIN, "optimize", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout)


def sattr(obj, key):
    """A string attribute as str (h5py gives fixed-length strings as bytes)."""
    v = obj.attrs[key]
    return v.decode() if isinstance(v, bytes) else v


def write(name, text):
    path = os.path.join(TMP, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def prototype():
    spec = os.path.join(SRC, "sweeps", "optimize_prototype.yaml")
    out = os.path.join(TMP, "proto.h5")
    p = fpeg(spec, "-o", out, "--json", "--force")
    check(p.returncode == 0, "prototype: exit %d: %s" % (p.returncode, p.stderr))
    if p.returncode != 0:
        return
    d = json.loads(p.stdout)
    o, b = d["outputs"], d["best"]
    check(d["feasible"] is True and d["objective"] == "power" and d["sense"] == "maximize",
          "prototype: header %r" % {k: d[k] for k in ("feasible", "objective", "sense")})
    check(o["status"] == "ok", "prototype: status %s" % o["status"])
    check(o["gap"] >= 1e-3, "prototype: gap %.17g < 1 mm" % o["gap"])
    check(o["p_max"] <= 80e5, "prototype: p_max %.17g > 80 bar" % o["p_max"])
    check(20.0 <= o["f"] <= 40.0, "prototype: f %.17g outside 20..40 Hz" % o["f"])
    check(100 <= b["load"] <= 1500 and 0.025 <= b["stroke"] <= 0.045 and 2 <= b["mass"] <= 10
          and 0.040 <= b["bore"] <= 0.070,
          "prototype: best %r outside the box" % b)
    active = set()
    if abs(o["gap"] - 1e-3) <= 0.01 * 1e-3:
        active.add("gap")
    if abs(o["p_max"] - 80e5) <= 0.01 * 80e5:
        active.add("p_max")
    if abs(o["f"] - 20) <= 0.2 or abs(o["f"] - 40) <= 0.4:
        active.add("f")
    check(set(d["active_constraints"]) == active and active,
          "prototype: active %r, expected %r" % (d["active_constraints"], active))
    check(d["evaluations"] <= 4000, "prototype: %d evaluations" % d["evaluations"])
    check(d["refined_steps_per_cycle"] == 4 * d["steps_per_cycle"], "prototype: refined steps")
    check(abs(d["refined"]["power"] - o["power"]) <= 1e-4 * o["power"],
          "prototype: refined power %g vs %g" % (d["refined"]["power"], o["power"]))
    check(not glob.glob(out + ".tmp*"), "prototype: %s.tmp* left behind" % out)

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = xr.open_dataset(out, engine="h5netcdf")
        best = xr.open_dataset(out, engine="h5netcdf", group="best")
        fine = xr.open_dataset(out, engine="h5netcdf", group="best_refined")
    n = d["evaluations"]
    check(dict(ds.sizes) == {"eval": n}, "h5: sizes %r" % dict(ds.sizes))
    for v in ("start", "eval_index", "load", "stroke", "mass", "objective", "feasible",
              "status", "constraint_gap", "constraint_p_max", "constraint_f"):
        check(v in ds.variables and ds[v].dims == ("eval",), "h5: variable %s" % v)
    check(ds["stroke"].attrs.get("units") == "m" and ds["load"].attrs.get("units") == "N s/m",
          "h5: units")
    check(ds["objective"].attrs.get("units") == "W", "h5: objective units")
    check(ds["status"].attrs.get("flag_meanings", "").startswith("ok not_converged"),
          "h5: status flags")
    for k, want in (("kind", "optimize"), ("objective", "power"), ("sense", "maximize"),
                    ("variables", "load stroke mass bore"), ("algorithm", "auto"),
                    ("stop_reason", d["stop_reason"]), ("Conventions", "CF-1.8"),
                    ("model", "otto")):
        check(ds.attrs.get(k) == want, "h5: attr %s = %r, expected %r" % (k, ds.attrs.get(k), want))
    check(int(ds.attrs["evaluations"]) == n, "h5: evaluations attr")
    check(ds.attrs.get("source", "").startswith("fpeg "), "h5: source")
    check(len(ds.attrs.get("spec_sha256", "")) == 64, "h5: spec_sha256")
    start = ds["start"].values
    check(start[0] == -1 and (np.diff(start) >= 0).all(), "h5: starts in order")
    # One start count everywhere (issue 13, 2.10): the spec asks for 8
    # sample starts, auto adds the spec's start: 9 local searches, in the
    # JSON, the plan, the `starts` attribute and the ids of `start` (the
    # sample's -1 is not a start).
    check(d["starts"] == 9 and "+ 9 LN_COBYLA starts" in d["plan"],
          "starts: json %r, plan %r" % (d["starts"], d["plan"]))
    check(int(ds.attrs["starts"]) == d["starts"] and int(ds.attrs["starts_requested"]) == 8,
          "h5: starts %r, starts_requested %r" % (ds.attrs.get("starts"),
                                                  ds.attrs.get("starts_requested")))
    check(len(set(start[start >= 0].tolist())) == d["starts"],
          "h5: %d distinct start ids" % len(set(start[start >= 0].tolist())))
    summ = subprocess.run([os.environ.get("FPEG_PYTHON", "/usr/bin/python3"),
                           os.path.join(SRC, "postproc", "fpeg-plot"), "summary", out],
                          capture_output=True, text=True, timeout=120)
    check(summ.returncode == 0 and
          re.search(r"^starts:\s+9 \(after a %d-point global sample\)$"
                    % int((start < 0).sum()), summ.stdout, re.M),
          "fpeg-plot summary starts: %s %s" % (summ.stdout, summ.stderr))
    feas = ds["feasible"].values.astype(bool)
    obj = ds["objective"].values
    check(abs(obj[feas].max() - o["power"]) == 0.0, "h5: best is the best feasible row")
    check(((ds["constraint_gap"].values[feas] >= 1e-3) & (ds["constraint_p_max"].values[feas] <= 80e5)).all(),
          "h5: feasible rows meet the constraints")
    for k in ("load", "stroke", "mass"):
        check(best.attrs[k] == b[k], "h5: best %s %r vs %r" % (k, best.attrs[k], b[k]))
    check(best.attrs["power"] == o["power"] and best.attrs["status"] == "ok", "h5: best power")
    check(fine.attrs["steps_per_cycle"] == d["refined_steps_per_cycle"] and
          fine.attrs["power"] == d["refined"]["power"], "h5: best_refined")
    ds.close()
    best.close()
    fine.close()

    # The human output: the design in display units, constraint activity.
    p = fpeg(spec, "-o", out, "--force")
    check(p.returncode == 0, "human: exit %d" % p.returncode)
    for word in ("best design:", "constraints:", " mm ", " bar ", "active", "evaluations",
                 "wrote"):
        check(word in p.stdout, "human output lacks %r:\n%s" % (word, p.stdout))


SMALL = """model: otto
parameters: {eta_comb: 0.5}
optimize:
  maximize: power
  variables:
    load:   {from: 100, to: 1500}
    stroke: {from: 25 mm, to: 45 mm}
  constraints:
    gap: {min: %s}
  algorithm: %s
  starts: 3
  max_evals: %d
"""


def exits():
    spec = write("small.yaml", SMALL % ("3 mm", "auto", 200))
    out = os.path.join(TMP, "small_opt.h5")
    for stale in (out, os.path.join(TMP, "bad.h5")):
        if os.path.exists(stale):
            os.remove(stale)
    p = fpeg(spec)  # default name, in the current directory
    check(p.returncode == 0 and os.path.exists(out),
          "default output: exit %d, %s exists %s" % (p.returncode, out, os.path.exists(out)))
    size = os.path.getsize(out) if os.path.exists(out) else -1
    p = fpeg(spec)
    check(p.returncode == 2 and "--force" in p.stderr and os.path.getsize(out) == size,
          "existing file: exit %d, %s" % (p.returncode, p.stderr))
    p = fpeg(spec, "--force")
    check(p.returncode == 0, "--force: exit %d" % p.returncode)

    # threads do not change the answer
    r1 = fpeg(spec, "-o", "t1.h5", "--force", "--json", "--threads", "1")
    r2 = fpeg(spec, "-o", "t2.h5", "--force", "--json", "--threads", "2")
    if r1.returncode == 0 and r2.returncode == 0:
        a, b = json.loads(r1.stdout), json.loads(r2.stdout)
        check(a["best"] == b["best"] and a["evaluations"] == b["evaluations"],
              "threads: %r vs %r" % (a["best"], b["best"]))
    else:
        check(False, "threads: exits %d %d" % (r1.returncode, r2.returncode))

    # infeasible everywhere
    bad = write("nowhere.yaml", SMALL % ("50 mm", "auto", 150))
    p = fpeg(bad, "-o", "nowhere.h5", "--force", "--json")
    check(p.returncode == 1, "infeasible: exit %d" % p.returncode)
    check("no feasible design found in" in p.stderr and "gap < 50 mm" in p.stderr,
          "infeasible: stderr %r" % p.stderr)
    try:
        d = json.loads(p.stdout)
        check(d["feasible"] is False and d["best"] is None and d["evaluations"] > 0,
              "infeasible: json %r" % d)
    except ValueError:
        check(False, "infeasible: no JSON: %r" % p.stdout)
    with h5py.File(os.path.join(TMP, "nowhere.h5")) as f:
        check(f["feasible"][:].sum() == 0 and "best" not in f and f.attrs["feasible"] == 0,
              "infeasible: file")

    # bad specs: exit 2, the file and the place named
    cases = [
        ("bad_obj.yaml", SMALL.replace("maximize: power", "maximize: powr") % ("3 mm", "auto", 100),
         "bad_obj.yaml:4:13:"),
        ("bad_var.yaml", SMALL.replace("load:   {", "lode:   {") % ("3 mm", "auto", 100),
         "bad_var.yaml:6:5:"),
        ("bad_alg.yaml", SMALL % ("3 mm", "LN_COBYLAA", 100),
         "bad_alg.yaml:10:14: unknown algorithm 'LN_COBYLAA'"),
        ("bad_grad.yaml", SMALL % ("3 mm", "LD_SLSQP", 100), "bad_grad.yaml:10:14:"),
    ]
    for name, text, want in cases:
        p = fpeg(write(name, text), "-o", "bad.h5", "--force")
        check(p.returncode == 2 and want in p.stderr,
              "%s: exit %d, stderr %r, expected %r" % (name, p.returncode, p.stderr, want))
    check(not os.path.exists(os.path.join(TMP, "bad.h5")), "a bad spec wrote a file")
    # a coarse integration: the 4x re-run disagrees, and says so
    coarse = write("coarse.yaml", (SMALL % ("3 mm", "auto", 100)).replace(
        "optimize:", "integrator: {steps_per_cycle: 16}\noptimize:"))
    p = fpeg(coarse, "-o", "coarse.h5", "--force", "--json")
    check(p.returncode == 0 and "warning" in p.stderr and "from 16 to 64 steps/cycle" in p.stderr,
          "coarse: exit %d, stderr %r" % (p.returncode, p.stderr))
    if p.returncode == 0:
        d = json.loads(p.stdout)
        check(d["refine_rel"] > 1e-6 and d["refined_steps_per_cycle"] == 64,
              "coarse: refine_rel %r" % d["refine_rel"])

    p = subprocess.run([BIN, "optimize", "--help"], capture_output=True, text=True)
    check(p.returncode == 0 and "Usage: fpeg optimize" in p.stdout, "--help")
    p = fpeg()
    check(p.returncode == 2, "no spec: exit %d" % p.returncode)


def stops():
    # SIGINT during the local searches: never converging (xtol_rel 0), huge budget
    long = write("long.yaml", (SMALL % ("3 mm", "LN_COBYLA", 10000000)).replace(
        "starts: 3", "starts: 400\n  xtol_rel: 0"))
    out = os.path.join(TMP, "long.h5")
    proc = subprocess.Popen([BIN, "optimize", long, "-o", out, "--force", "--json"],
                            cwd=TMP, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    try:
        so, se = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        so, se = proc.communicate()
        check(False, "SIGINT: no clean stop within 30 s")
    check(proc.returncode == 130, "SIGINT: exit %d, %s" % (proc.returncode, se))
    check("interrupted" in se, "SIGINT: stderr %r" % se)
    try:
        d = json.loads(so)
        check(d["stop_reason"] == "interrupted" and d["feasible"] and d["evaluations"] < 10000000,
              "SIGINT: %r" % {k: d.get(k) for k in ("stop_reason", "feasible", "evaluations")})
        with h5py.File(out) as f:
            check(sattr(f, "stop_reason") == "interrupted" and
                  len(f["objective"]) == d["evaluations"], "SIGINT: file")
    except ValueError:
        check(False, "SIGINT: no JSON: %r" % so)

    # max_time: the wall-clock limit ends an auto run in its global sample.
    # It is checked after the first batch, which always completes: a limit
    # of 1 ns has passed by then on any machine, so the run stops after
    # exactly one batch whatever the machine's speed or load (issue 14: a
    # 0.5 s limit once ended a loaded run before any evaluation).
    timed = write("timed.yaml", (SMALL % ("3 mm", "auto", 10000000)).replace(
        "starts: 3", "starts: 3\n  max_time: 1e-9 s"))
    p = fpeg(timed, "-o", "timed.h5", "--force", "--json")
    check(p.returncode == 0, "max_time: exit %d %s" % (p.returncode, p.stderr))
    if p.returncode == 0:
        d = json.loads(p.stdout)
        check(d["stop_reason"] == "max_time" and d["feasible"], "max_time: %r" % d["stop_reason"])
        check(0 < d["evaluations"] <= 2048,
              "max_time: one batch of the sample, got %r" % d["evaluations"])
        check("max_time" in p.stderr, "max_time: stderr %r" % p.stderr)
        with h5py.File(os.path.join(TMP, "timed.h5")) as f:
            check(len(f["objective"]) == d["evaluations"], "max_time: file")


def short_options():
    """-j is --json, -T --threads, -f --force (issue 13, 2.11)."""
    spec = write("short.yaml", SMALL % ("3 mm", "auto", 120))
    out = os.path.join(TMP, "short_opt.h5")
    p = fpeg(spec, "-o", out, "-j", "-T", "1", "-f")
    check(p.returncode == 0, "short options: exit %d %s" % (p.returncode, p.stderr))
    if p.returncode == 0:
        d = json.loads(p.stdout)
        q = fpeg(spec, "-o", out, "--json", "--threads", "2", "--force")
        check(q.returncode == 0 and json.loads(q.stdout)["best"] == d["best"],
              "short options: -j -T 1 -f differs from --json --threads 2 --force")
    p = fpeg(spec, "-o", out, "-T", "0")
    check(p.returncode == 2 and "--threads" in p.stderr, "-T 0: %d %s" % (p.returncode, p.stderr))


def main():
    short_options()
    prototype()
    exits()
    stops()
    if FAILS:
        print("%d check(s) failed" % len(FAILS))
        sys.exit(1)
    print("test_optimize_cli.py: ok")


if __name__ == "__main__":
    main()
