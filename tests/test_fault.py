#!/usr/bin/env python3
"""Fault injection (issue 14 item 11, SQLite's habit).

tests/fpeg_fault is fpeg with src/fault.h compiled in: FPEG_FAULT="KIND:N"
makes the Nth call of KIND (malloc, write, fsync, rename, hdf5) and every
later one fail, as a full or broken disk would.  For a small sweep, a resume
of an interrupted sweep and an optimizer run, N loops over the calls the run
makes, and every run must end as a user can live with:

  - no crash: an exit status of 0, 1 (a failure) or, for a malloc that fails
    while the spec is read, 2 with "out of memory" (spec errors are exit 2),
    never a signal;
  - a failure says so: a line "fpeg: ..." (or FILE:LINE:COL) on stderr;
  - no half-written output: OUT.h5 exists only when complete (then equal to
    an uninterrupted run's), and no OUT.h5.tmp is left behind;
  - the journal stays resumable: after a failure, --resume (without faults)
    completes and gives the same data as an uninterrupted run.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

from fpeg_testlib import FAILS, OPT_SPEC, check, h5_content as data, tmp_files

BIN = os.environ.get("FPEG_BIN", "build/fpeg")
FAULT = os.environ.get("FPEG_FAULT_BIN", "build/tests/fpeg_fault")
TMP = os.environ.get("FPEG_TEST_TMP") or tempfile.mkdtemp(prefix="fpeg_fault_")
KINDS = ("malloc", "write", "fsync", "rename", "hdf5")
# Root attributes that differ between two runs of the same spec.
runs = 0


SWEEP = """model: otto
axes:
  stroke: {from: 30 mm, to: 40 mm, num: 25}
  load:   {values: [200, 395, 600, 800]}
  mass:   {values: [4 kg, 5 kg, 6 kg]}
"""

OPT = OPT_SPEC


def run(binary, args, cwd, fault=None, report=False):
    env = dict(os.environ)
    env.pop("FPEG_FAULT", None)
    env.pop("FPEG_FAULT_REPORT", None)
    if fault:
        env["FPEG_FAULT"] = fault
    if report:
        env["FPEG_FAULT_REPORT"] = "1"
    global runs
    runs += 1
    return subprocess.run([binary, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=120)


def counts(args, cwd):
    """Calls of each kind in one fault-free run of the fault build."""
    p = run(FAULT, args, cwd, report=True)
    assert p.returncode == 0, p.stderr
    m = re.search(r"fpeg-fault:((?: \w+ \d+)+)", p.stderr)
    assert m, p.stderr
    w = m.group(1).split()
    return {w[i]: int(w[i + 1]) for i in range(0, len(w), 2)}


def sample(total, k=12):
    """1..k and k more spread up to total: the first calls (set-up) and the
    last (the final write) are where the paths differ."""
    if total <= 2 * k:
        return list(range(1, total + 1))
    spread = {int(round(1 + (total - 1) * i / (k - 1))) for i in range(k)}
    return sorted(set(range(1, k + 1)) | spread | {total})


def judge(what, p, d, out, ref, kind):
    """The checks every faulted run must pass; returns the exit status."""
    rc = p.returncode
    err = p.stderr.strip()
    tag = "%s (%s): exit %d, stderr %r" % (what, kind, rc, err[-300:])
    check(rc >= 0, "no crash: " + tag)
    ok_exit = rc in (0, 1) or (rc == 2 and kind == "malloc" and "out of memory" in err)
    check(ok_exit, "exit 0 or 1: " + tag)
    if rc != 0:
        check(re.search(r"(^|\n)(fpeg: |\S+: )\S", err) is not None,
              "a clear message: " + tag)
    path = os.path.join(d, out)
    if os.path.exists(path):
        check(data(path) == ref, "OUT only when complete: " + tag)
    check(not tmp_files(d, out), "no tmp left: %s %r" % (tag, tmp_files(d, out)))
    return rc


def fresh(name, text):
    d = os.path.join(TMP, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    with open(os.path.join(d, "spec.yaml"), "w") as f:
        f.write(text)
    return d


def sweep_cases():
    base = fresh("ref", SWEEP)
    p = run(BIN, ["sweep", "spec.yaml", "-o", "out.h5", "-T", "2", "-q"], base)
    assert p.returncode == 0, p.stderr
    ref = data(os.path.join(base, "out.h5"))
    args = ["sweep", "spec.yaml", "-o", "out.h5", "-T", "2", "-q"]
    total = counts(args, fresh("count", SWEEP))
    print("sweep calls:", total)
    for kind in KINDS:
        check(total[kind] > 0 or kind == "hdf5", "the sweep makes %s calls" % kind)
        for n in sample(total[kind]):
            d = fresh("sweep_%s_%d" % (kind, n), SWEEP)
            p = run(FAULT, args, d, fault="%s:%d" % (kind, n))
            rc = judge("sweep %s:%d" % (kind, n), p, d, "out.h5", ref, kind)
            if rc == 0:
                continue
            # Whatever failed, a plain --resume finishes the job.
            has_journal = os.path.exists(os.path.join(d, "out.h5.partial"))
            q = run(FAULT, args + ["--resume"], d)
            check(q.returncode == 0,
                  "resume after %s:%d (journal %s): exit %d %r" %
                  (kind, n, has_journal, q.returncode, q.stderr[-300:]))
            if q.returncode == 0:
                check(data(os.path.join(d, "out.h5")) == ref,
                      "resume after %s:%d gives the uninterrupted file" % (kind, n))
                check(not os.path.exists(os.path.join(d, "out.h5.partial")),
                      "resume after %s:%d removes the journal" % (kind, n))
    return ref, args


def resume_cases(ref, args):
    """Faults while resuming a journal that holds part of the sweep."""
    # A journal with some slabs: the 3rd write (the 2nd slab append) fails.
    seed = fresh("seed", SWEEP)
    p = run(FAULT, args, seed, fault="write:3")
    check(p.returncode == 1 and os.path.exists(os.path.join(seed, "out.h5.partial")),
          "a partial journal to resume: exit %d %r" % (p.returncode, p.stderr))
    journal = os.path.join(seed, "out.h5.partial")
    if not os.path.exists(journal):
        return
    total = counts(args + ["--resume"], copy_of(seed, "count_resume"))
    print("resume calls:", total)
    for kind in KINDS:
        for n in sample(total[kind], 8):
            d = copy_of(seed, "resume_%s_%d" % (kind, n))
            p = run(FAULT, args + ["--resume"], d, fault="%s:%d" % (kind, n))
            rc = judge("resume %s:%d" % (kind, n), p, d, "out.h5", ref, kind)
            if rc != 0:
                q = run(FAULT, args + ["--resume"], d)
                check(q.returncode == 0 and data(os.path.join(d, "out.h5")) == ref,
                      "second resume after %s:%d: exit %d %r" %
                      (kind, n, q.returncode, q.stderr[-300:]))


def copy_of(src, name):
    d = os.path.join(TMP, name)
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(src, d)
    return d


def optimizer_cases():
    base = fresh("opt_ref", OPT)
    args = ["optimize", "spec.yaml", "-o", "opt.h5", "--threads", "2"]
    p = run(BIN, args, base)
    assert p.returncode == 0, p.stderr
    ref = data(os.path.join(base, "opt.h5"))
    total = counts(args, fresh("opt_count", OPT))
    print("optimize calls:", total)
    for kind in KINDS:
        for n in sample(total[kind], 8):
            d = fresh("opt_%s_%d" % (kind, n), OPT)
            p = run(FAULT, args, d, fault="%s:%d" % (kind, n))
            judge("optimize %s:%d" % (kind, n), p, d, "opt.h5", ref, kind)


def main():
    if not os.path.exists(FAULT):
        print("FAILED: no fault build at", FAULT)
        return 1
    ref, args = sweep_cases()
    resume_cases(ref, args)
    optimizer_cases()
    print("test_fault: %d runs, %d failed checks" % (runs, len(FAILS)))
    return 1 if len(FAILS) else 0


if __name__ == "__main__":
    sys.exit(main())
