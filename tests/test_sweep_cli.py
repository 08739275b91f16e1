"""`fpeg sweep` end to end, through the binary ($FPEG_BIN):

- a sweep cell equals `fpeg run --json` on the same parameters and
  integrator settings, every output bit for bit;
- 1 thread and 2 threads give identical files (every variable, bit for bit);
- SIGTERM half-way: exit 143, the resume message, no OUT.h5 but
  OUT.h5.partial; the printed resume command completes it to the same data
  as an uninterrupted run; SIGINT: exit 130; kill -9 leaves a journal that
  --resume completes, also with a torn record appended to it; a changed spec
  is refused on resume;
- the file opens in xarray with the h5netcdf and netcdf4 engines under
  warnings-as-errors, dimensions in spec order with coordinates and units;
  `ncdump -h` shows named dimensions;
- bad specs give FILE:LINE:COLUMN: messages and exit 2 (the `# expect:`
  lines of tests/data/spec); an existing output is refused without --force
  and replaced with it; all-invalid cases exit 2;
- `fpeg sweep check sweeps/fig3.yaml` prints the spec's case count;
- a Latin-hypercube spec writes a `case` dimension with its parameters.
Scratch: $FPEG_TEST_TMP.
"""
import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
import warnings

import h5py
import numpy as np
import xarray as xr
import yaml

# Imported outside the warnings-as-errors blocks (Debian's netCDF4 warns at
# import about numpy's ABI, which says nothing about our files).
import h5netcdf  # noqa: F401
import netCDF4  # noqa: F401
from fpeg_testlib import FAILS, check

T0 = time.time()


def source_dir():
    d = os.environ.get("FPEG_SOURCE_DIR")
    if d:
        return d
    return os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


SRC = source_dir()
BIN = os.environ.get("FPEG_BIN") or os.path.join(SRC, "build", "fpeg")
TMP = os.environ.get("FPEG_TEST_TMP") or "/tmp/fpeg_test_sweep_cli"
# Scratch for this file only: the C test test_sweep may share FPEG_TEST_TMP.
TMP = os.path.join(TMP, "cli")
shutil.rmtree(TMP, ignore_errors=True)
os.makedirs(TMP)


def fpeg(args, cwd=TMP, timeout=120):
    p = subprocess.run([BIN] + list(args), cwd=cwd, capture_output=True,
                       text=True, timeout=timeout)
    return p


def write(name, text):
    path = os.path.join(TMP, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def section(name):
    print("-- %s (%.1f s)" % (name, time.time() - T0), flush=True)


# Names the file must hold beside the outputs: read from the headers so the
# list cannot drift from the library.
def header_outputs():
    with open(os.path.join(SRC, "include", "fpeg", "engine.h")) as f:
        engine = f.read()
    m = re.search(r"#define FPEG_OUTPUT_LIST\(X\)(.*?)\n\s*\n", engine, re.S)
    return re.findall(r"X\((\w+),\s*(\w+),\s*\"", m.group(1))


OUTPUTS = [n for n, _ in header_outputs()]
REALGAS_ONLY = ("T_max", "gamma_eff")
VOLATILE_ATTRS = ("history", "start_time", "end_time", "threads")


def datasets(path):
    """name -> numpy array of every dataset, and the root attributes."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
        f.visititems(visit)
        attrs = {}
        for k in f.attrs:
            v = f.attrs[k]
            attrs[k] = v.decode() if isinstance(v, bytes) else v
    return out, attrs


def same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def compare_files(tag, a, b, expect_same_attrs=True):
    da, aa = datasets(a)
    db, ab = datasets(b)
    check(sorted(da) == sorted(db), "%s: dataset lists differ: %s vs %s"
          % (tag, sorted(da), sorted(db)))
    for name in da:
        if name in db:
            check(same_bits(da[name], db[name]),
                  "%s: dataset %s differs" % (tag, name))
    if expect_same_attrs:
        for k in set(aa) | set(ab):
            if k in VOLATILE_ATTRS:
                continue
            va, vb = aa.get(k), ab.get(k)
            check(np.array_equal(np.asarray(va), np.asarray(vb)),
                  "%s: attribute %s: %r vs %r" % (tag, k, va, vb))
    return da


def status_names(path):
    with h5py.File(path, "r") as f:
        meanings = f["status"].attrs["flag_meanings"]
        values = list(f["status"].attrs["flag_values"])
    if isinstance(meanings, bytes):
        meanings = meanings.decode()
    return dict(zip(values, meanings.split()))


# ---------------------------------------------------------------------------
def test_cells_equal_fpeg_run():
    section("sweep cells equal fpeg run --json")
    spec = write("tiny.yaml",
                 "model: otto\n"
                 "title: tiny grid\n"
                 "parameters: {eta_comb: 0.5, mass: 5.25 kg}\n"
                 "axes:\n"
                 "  p_intake: {from: 1.2 bar, to: 2.0 bar, num: 3}\n"
                 "  stroke: {from: 31 mm, to: 35.5 mm, num: 2}\n"
                 "integrator: {steps_per_cycle: 300, rtol: 1e-9, max_cycles: 500}\n"
                 "output: tiny.h5\n")
    p = fpeg(["sweep", spec, "--threads", "2", "--quiet"])
    check(p.returncode == 0, "tiny sweep: rc %d: %s" % (p.returncode, p.stderr))
    out = os.path.join(TMP, "tiny.h5")
    check(os.path.exists(out), "output: path from the spec's output: key")
    check(p.stderr == "", "--quiet: stderr %r" % p.stderr)
    m = re.search(r"^wrote tiny\.h5 \(6 cases: (.*)\) in [0-9.:]+ ", p.stdout, re.M)
    check(m is not None, "final line: %r" % p.stdout)
    check(not os.path.exists(out + ".partial"), "journal removed after the run")
    if not os.path.exists(out):
        return
    d, attrs = datasets(out)
    names = status_names(out)
    check(same_bits(d["p_intake"], np.array([1.2e5, 1.6e5, 2.0e5])),
          "p_intake coordinate %r" % d["p_intake"])
    check(np.allclose(d["stroke"], [0.031, 0.0355], rtol=1e-15, atol=0),
          "stroke coordinate %r" % d["stroke"])
    check(d["power"].shape == (3, 2), "power shape %s" % (d["power"].shape,))
    if m:
        counts = dict((k, int(v)) for v, k in
                      (c.split() for c in m.group(1).split(", ")))
        st = [names[v] for v in d["status"].ravel()]
        check(counts == {k: st.count(k) for k in set(st)},
              "final line counts %s vs file %s" % (counts, st))
    check(attrs.get("title") == "tiny grid", "title %r" % attrs.get("title"))
    check(attrs.get("integrator_steps_per_cycle") == 300, "integrator attr")
    for (i, j) in ((0, 0), (2, 1), (1, 0)):
        pi, st = d["p_intake"][i], d["stroke"][j]
        r = fpeg(["run", "--json", "--set", "p_intake=%r" % float(pi),
                  "--set", "stroke=%r" % float(st), "--set", "eta_comb=0.5",
                  "--set", "mass=5.25", "-n", "300", "--rtol", "1e-9",
                  "--max-cycles", "500"])
        check(r.returncode == 0, "fpeg run: %s" % r.stderr)
        js = json.loads(r.stdout)
        check(names[d["status"][i, j]] == js["status"],
              "cell (%d,%d) status %s vs run %s" % (i, j, names[d["status"][i, j]],
                                                    js["status"]))
        n = 0
        for name in OUTPUTS:
            if name in REALGAS_ONLY:
                check(name not in d and name not in js, "%s absent for otto" % name)
                continue
            want = js[name]
            got = d[name][i, j]
            if want is None:
                ok = not np.isfinite(got)
            else:
                ok = same_bits(np.float64(got), np.float64(want))
            n += 1
            check(ok, "cell (%d,%d) %s: sweep %r vs run %r" % (i, j, name, got, want))
        check(n == len(OUTPUTS) - 2, "compared %d outputs" % n)
    return out


def test_threads_identical():
    section("1 vs 2 threads")
    spec = write("thr.yaml",
                 "model: otto\n"
                 "parameters: {eta_comb: 0.5}\n"
                 "axes:\n"
                 "  p_intake: {from: 1 bar, to: 2 bar, num: 9}\n"
                 "  stroke: {from: 30 mm, to: 40 mm, num: 8}\n"
                 "  mass: {values: [3 kg, 8 kg]}\n"
                 "  load: {from: 200, to: 800, num: 5}\n")
    a = os.path.join(TMP, "thr1.h5")
    b = os.path.join(TMP, "thr2.h5")
    p1 = fpeg(["sweep", spec, "-o", a, "--threads", "1", "-q"])
    p2 = fpeg(["sweep", spec, "-o", b, "--threads", "2", "-q"])
    check(p1.returncode == 0 and p2.returncode == 0,
          "thread sweeps: %s %s" % (p1.stderr, p2.stderr))
    if p1.returncode or p2.returncode:
        return
    d = compare_files("1 vs 2 threads", a, b)
    _, a1 = datasets(a)
    _, a2 = datasets(b)
    check(a1.get("threads") == 1 and a2.get("threads") == 2,
          "threads attributes %r %r" % (a1.get("threads"), a2.get("threads")))
    st = d["status"]
    check(st.shape == (9, 8, 2, 5), "status shape %s" % (st.shape,))
    # The grid is meant to hold several statuses (collisions at light loads).
    check(len(np.unique(st)) >= 2, "statuses %s" % np.unique(st))


def test_xarray(path):
    section("xarray / ncdump")
    for engine in ("h5netcdf", "netcdf4"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            ds = xr.open_dataset(path, engine=engine)
            ds.load()
        tag = "xarray/" + engine
        check(list(ds.dims) == ["p_intake", "stroke"] or
              tuple(ds["power"].dims) == ("p_intake", "stroke"),
              "%s: dims %s" % (tag, list(ds.dims)))
        check(tuple(ds["power"].dims) == ("p_intake", "stroke"),
              "%s: power dims %s" % (tag, ds["power"].dims))
        check(dict(ds.sizes) == {"p_intake": 3, "stroke": 2}, "%s: sizes" % tag)
        check(np.array_equal(ds["p_intake"].values, [1.2e5, 1.6e5, 2.0e5]),
              "%s: p_intake values" % tag)
        check(ds["p_intake"].attrs.get("units") == "Pa", "%s: p_intake units" % tag)
        check(ds["stroke"].attrs.get("units") == "m", "%s: stroke units" % tag)
        check(ds["power"].attrs.get("units") == "W", "%s: power units" % tag)
        check(ds["f"].attrs.get("units") == "Hz", "%s: f units" % tag)
        check(ds["status"].dtype == np.int8, "%s: status int8" % tag)
        v = ds["power"].sel(p_intake=1.6e5).values
        check(v.shape == (2,) and np.all(np.isfinite(v)), "%s: sel %s" % (tag, v))
        ds.close()
    p = subprocess.run(["ncdump", "-h", path], capture_output=True, text=True,
                       timeout=60)
    check(p.returncode == 0 and p.stderr == "", "ncdump -h: %s" % p.stderr)
    check("dimensions:\n\tp_intake = 3 ;\n\tstroke = 2 ;\n" in p.stdout,
          "ncdump dimensions: %s" % p.stdout[:300])
    check("double power(p_intake, stroke) ;" in p.stdout, "ncdump power variable")


# ---------------------------------------------------------------------------
def kill_spec(name, extra=""):
    """A grid sized from a calibration run to take about 9 s on 2 threads:
    slabs grow to about a second of work, so a signal at an eighth of the
    cases lands with several slabs still to run even when the machine turns
    out 2-3x faster than the (short, loaded) calibration said."""
    cal = write("cal.yaml",
                "model: otto\n"
                "parameters: {eta_comb: 0.5}\n"
                "axes:\n"
                "  p_intake: {from: 1.1 bar, to: 1.9 bar, num: 10}\n"
                "  stroke: {from: 31 mm, to: 36 mm, num: 40}\n"
                "integrator: {steps_per_cycle: 2048}\n")
    t = time.time()
    p = fpeg(["sweep", cal, "-o", os.path.join(TMP, "cal.h5"), "-T", "2",
              "--force"])
    dt = max(time.time() - t, 0.05)
    check(p.returncode == 0, "calibration: %s" % p.stderr)
    m = re.search(r"(\d+) cases/s", p.stderr)
    rate = float(m.group(1)) if m else 400 / dt
    # at least 100 rows (several slabs), so a signal at a quarter of the
    # cases lands mid-run however much faster the machine gets
    rows = int(min(max(9.0 * rate / 40, 100), 4000))
    print("calibration: %.0f cases/s -> %d x 40 cases" % (rate, rows), flush=True)
    return write(name,
                 "model: otto\n"
                 "parameters: {eta_comb: 0.5}\n"
                 "axes:\n"
                 "  p_intake: {from: 1.1 bar, to: 1.9 bar, num: %d}\n"
                 "  stroke: {from: 31 mm, to: 36 mm, num: 40}\n"
                 "integrator: {steps_per_cycle: 2048}\n%s" % (rows, extra))


JOURNAL_RECORD = 8 + 4 + 4 + 8 * len(OUTPUTS) + 8 * 5 + 8


def journal_records(path):
    """About how many records the journal holds (its header is 260 bytes
    and the command line)."""
    try:
        size = os.path.getsize(path)
    except OSError:
        return 0
    return max(0, size - 400) // JOURNAL_RECORD


def start_and_kill(spec, out, ncases, sig, after, during=None):
    """Starts a sweep; once journaled records exist and `after` s have passed
    or an eighth of the cases is done (the machine may be faster than the
    calibration said), calls during() and signals."""
    proc = subprocess.Popen([BIN, "sweep", spec, "-o", out, "-T", "2"],
                            cwd=TMP, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    t = time.time()
    while time.time() - t < 30:
        if proc.poll() is not None:
            break
        n = journal_records(out + ".partial")
        if n > 0 and (time.time() - t >= after or n >= ncases // 8):
            break
        time.sleep(0.01)
    if during and proc.poll() is None:
        during()
    still = proc.poll() is None
    check(still, "the sweep finished before it could be killed (%.1f s); "
          "the calibration is off" % (time.time() - t))
    if still:
        proc.send_signal(sig)
    tk = time.time()
    so, se = proc.communicate(timeout=60)
    return proc.returncode, so, se, time.time() - tk


def test_interrupt_and_resume():
    section("interrupt and resume")
    spec = kill_spec("kill.yaml")
    ref = os.path.join(TMP, "ref.h5")
    t = time.time()
    p = fpeg(["sweep", spec, "-o", ref, "-T", "2", "-q"])
    check(p.returncode == 0, "reference run: %s" % p.stderr)
    print("reference run %.1f s" % (time.time() - t), flush=True)
    with h5py.File(ref, "r") as f:
        ncases = f["status"].size

    # SIGTERM half-way.
    out = os.path.join(TMP, "term.h5")
    rc, so, se, lag = start_and_kill(spec, out, ncases, signal.SIGTERM, 1.5)
    check(rc == 143, "SIGTERM: exit %r (want 143): %s" % (rc, se))
    # That it stopped early is `done < total` below (no wall-clock limit:
    # a loaded machine answers late, not wrongly).
    print("SIGTERM answered after %.1f s" % lag, flush=True)
    m = re.search(r"fpeg: sweep: interrupted after (\d+) of (\d+) cases; "
                  r"resume with: (fpeg sweep .* --resume)\n", se)
    check(m is not None, "resume message in %r" % se)
    check(not os.path.exists(out), "no OUT.h5 after SIGTERM")
    check(not os.path.exists(out + ".tmp"), "no OUT.h5.tmp after SIGTERM")
    check(os.path.exists(out + ".partial"), "OUT.h5.partial after SIGTERM")
    if m:
        done, total = int(m.group(1)), int(m.group(2))
        check(total == ncases and 0 < done < total,
              "interrupted after %d of %d (%d cases)" % (done, total, ncases))
        cmd = shlex.split(m.group(3))
        check(cmd[:2] == ["fpeg", "sweep"] and cmd[2] == spec and
              cmd[3:] == ["-o", out, "--resume"], "resume command %r" % cmd)
        # Without --resume or --force the journal is not clobbered.
        p = fpeg(["sweep", spec, "-o", out, "-q"])
        check(p.returncode == 2 and "--resume" in p.stderr,
              "fresh run over a journal: rc %d %r" % (p.returncode, p.stderr))
        p = subprocess.run([BIN] + cmd[1:] + ["-T", "2"], cwd=TMP,
                           capture_output=True, text=True, timeout=120)
        check(p.returncode == 0, "resume: rc %d: %s" % (p.returncode, p.stderr))
        check(re.search(r"resuming .*: %d of %d cases done" % (done, total),
                        p.stderr) is not None, "resume note: %r" % p.stderr)
        check(not os.path.exists(out + ".partial"), "journal gone after resume")
        if os.path.exists(out):
            compare_files("SIGTERM + resume vs uninterrupted", out, ref)
            _, attrs = datasets(out)
            hist = attrs.get("history", "")
            check("resumed after %d of %d cases" % (done, total) in hist
                  and hist.count("fpeg sweep") == 2,
                  "history %r" % hist)
            st, en = attrs.get("start_time", ""), attrs.get("end_time", "")
            check(re.match(r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ$", st) and st <= en,
                  "start %r end %r" % (st, en))

    # SIGINT: exit 130; then a changed spec is refused on resume.
    out = os.path.join(TMP, "int.h5")

    def second_sweep():
        for extra in (["--force"], ["--resume"]):
            p = fpeg(["sweep", spec, "-o", out, "-q"] + extra)
            check(p.returncode == 2 and "is in use by another fpeg sweep" in p.stderr
                  and "rerun with --force" not in p.stderr,
                  "a second sweep %s into a running one: rc %d %r"
                  % (extra, p.returncode, p.stderr))
    rc, so, se, lag = start_and_kill(spec, out, ncases, signal.SIGINT, 0.3, second_sweep)
    check(rc == 130, "SIGINT: exit %r (want 130): %s" % (rc, se))
    check("interrupted after" in se and not os.path.exists(out),
          "SIGINT message / no output: %r" % se)
    with open(spec) as f:
        text = f.read()
    changed = write("kill_changed.yaml", text + "# an edit\n")
    shutil.copy(changed, os.path.join(TMP, "kill_edit.yaml"))
    edited = os.path.join(TMP, "kill_edit.yaml")
    p = fpeg(["sweep", edited, "-o", out, "--resume", "-q"])
    check(p.returncode == 2 and "spec changed since the interrupted run (sha256 "
          in p.stderr and "rerun with --force" in p.stderr,
          "changed spec: rc %d %r" % (p.returncode, p.stderr))
    check(os.path.exists(out + ".partial"), "journal kept after a refused resume")

    # kill -9: the journal survives; a torn record appended to it is ignored.
    out = os.path.join(TMP, "kill9.h5")
    rc, so, se, lag = start_and_kill(spec, out, ncases, signal.SIGKILL, 1.5)
    check(rc == -signal.SIGKILL, "kill -9: %r" % rc)
    check(not os.path.exists(out), "no OUT.h5 after kill -9")
    check(os.path.exists(out + ".partial"), "OUT.h5.partial after kill -9")
    with open(out + ".partial", "ab") as f:
        f.write(b"\x07" * 100)  # a torn record: part of one
    p = fpeg(["sweep", spec, "-o", out, "--resume", "-T", "2"])
    check(p.returncode == 0, "resume after kill -9: rc %d %s" % (p.returncode, p.stderr))
    # The kill itself may have torn the record it interrupted: then the tail
    # dropped is that part (less than one record) and our 100 bytes.
    m = re.search(r"ignored (\d+) bytes of a torn or damaged journal tail",
                  p.stderr)
    check(m is not None and 100 <= int(m.group(1)) < 100 + JOURNAL_RECORD,
          "torn record noted: %r" % p.stderr)
    check(not os.path.exists(out + ".partial"), "journal gone")
    if os.path.exists(out):
        compare_files("kill -9 + resume vs uninterrupted", out, ref)
    # Plain log lines without a terminal, and the final one.
    check(re.search(r"fpeg: sweep: %d of %d cases \(100\.0%%\), \d+ cases/s"
                    % (ncases, ncases), p.stderr) is not None,
          "progress log: %r" % p.stderr)


# ---------------------------------------------------------------------------
def test_bad_specs():
    section("bad specs")
    specdir = os.path.join(SRC, "tests", "data", "spec")
    names = ["bad_param_name", "bad_unit", "bad_inverted", "bad_dup_axis",
             "bad_top_key", "bad_syntax", "bad_values_dup"]
    for name in names:
        path = os.path.join(specdir, name + ".yaml")
        if not check(os.path.exists(path), "fixture %s" % path):
            continue
        with open(path) as f:
            first = f.readline()
        m = re.match(r"#\s*expect:\s*(.*)$", first)
        if not check(m, "%s: expect line" % name):
            continue
        want = m.group(1).strip()
        check(re.match(r"^%s\.yaml:\d+:\d+: " % name, want), "%s: expect form" % name)
        for cmd in (["sweep", "check", name + ".yaml"],
                    ["sweep", name + ".yaml", "-o", os.path.join(TMP, "bad.h5")]):
            p = fpeg(cmd, cwd=specdir)
            check(p.returncode == 2, "%s: %s exit %d" % (name, cmd[1], p.returncode))
            check(want in p.stderr.splitlines(),
                  "%s: %s stderr %r, expected %r" % (name, cmd[1], p.stderr, want))
        check(not os.path.exists(os.path.join(TMP, "bad.h5")), "no output for a bad spec")
    # Our own: an unknown integrator key with a suggestion.
    spec = write("badkey.yaml", "model: otto\naxes:\n  load: {values: [200, 300]}\n"
                 "integrator:\n  step_per_cycle: 100\n")
    p = fpeg(["sweep", "badkey.yaml"])
    check(p.returncode == 2 and re.match(r"^badkey\.yaml:5:3: .*step_per_cycle.*"
                                         r"steps_per_cycle", p.stderr),
          "unknown integrator key: rc %d %r" % (p.returncode, p.stderr))
    p = fpeg(["sweep", "missing.yaml"])
    check(p.returncode == 2 and "missing.yaml" in p.stderr, "missing spec: %r" % p.stderr)
    p = fpeg(["sweep", "check", os.path.join(SRC, "tests", "data", "spec", "optimize.yaml")])
    check(p.returncode == 2, "an optimize spec to sweep: rc %d %r" % (p.returncode, p.stderr))
    # Usage errors.
    for args in (["sweep"], ["sweep", "--threads", "0", spec], ["sweep", "--bogus", spec],
                 ["sweep", spec, "--resume", "--force"], ["sweep", "a.yaml", "b.yaml"]):
        p = fpeg(args)
        check(p.returncode == 2 and p.stderr.startswith("fpeg: sweep: "),
              "%s: rc %d %r" % (args, p.returncode, p.stderr))
    p = fpeg(["sweep", "--help"])
    check(p.returncode == 0 and "--resume" in p.stdout and "check" in p.stdout,
          "--help: %r" % p.stdout[:200])


def test_output_rules():
    section("output rules")
    spec = write("small.yaml", "model: otto\nparameters: {eta_comb: 0.5}\n"
                 "axes:\n  load: {values: [300, 400]}\n")
    # Default output: the spec's stem + .h5 in the current directory.
    sub = os.path.join(TMP, "cwd")
    os.makedirs(sub, exist_ok=True)
    p = fpeg(["sweep", spec, "-q"], cwd=sub)
    check(p.returncode == 0 and os.path.exists(os.path.join(sub, "small.h5")),
          "default output path: %s %s" % (p.stdout, p.stderr))
    out = os.path.join(TMP, "exists.h5")
    with open(out, "w") as f:
        f.write("not an HDF5 file\n")
    p = fpeg(["sweep", spec, "-o", out, "-q"])
    check(p.returncode == 2 and "--force" in p.stderr and "exists" in p.stderr,
          "existing output: rc %d %r" % (p.returncode, p.stderr))
    with open(out) as f:
        check(f.read() == "not an HDF5 file\n", "refused output untouched")
    p = fpeg(["sweep", spec, "-o", out, "--resume", "-q"])
    check(p.returncode == 2 and "--force" in p.stderr,
          "--resume with an output and no journal: rc %d %r" % (p.returncode, p.stderr))
    p = fpeg(["sweep", spec, "-o", out, "--force", "-q"])
    check(p.returncode == 0, "--force: rc %d %r" % (p.returncode, p.stderr))
    check(h5py.is_hdf5(out), "--force replaced the file with HDF5")
    if h5py.is_hdf5(out):
        d, _ = datasets(out)
        check(d["load"].tolist() == [300.0, 400.0], "forced file content")
    # --resume with neither journal nor output starts from the beginning.
    out2 = os.path.join(TMP, "fresh.h5")
    p = fpeg(["sweep", spec, "-o", out2, "--resume"])
    check(p.returncode == 0 and "starting from the first case" in p.stderr
          and os.path.exists(out2), "--resume without a journal: %r" % p.stderr)
    # All cases invalid: exit 2 with the first case's message; nothing written.
    bad = write("allbad.yaml", "model: otto\naxes:\n  eta_comb: {values: [1.5, 2.5]}\n")
    p = fpeg(["sweep", bad, "-o", os.path.join(TMP, "allbad.h5")])
    check(p.returncode == 2 and "eta_comb must lie in [0, 1] (got 1.5)" in p.stderr,
          "all invalid: rc %d %r" % (p.returncode, p.stderr))
    check(not os.path.exists(os.path.join(TMP, "allbad.h5")) and
          not os.path.exists(os.path.join(TMP, "allbad.h5.partial")),
          "all invalid: nothing written")
    # Some invalid: they are results with status invalid.
    half = write("half.yaml", "model: otto\naxes:\n  eta_comb: {values: [0.5, 1.5]}\n"
                 "  load: {values: [300, 400, 500]}\n")
    p = fpeg(["sweep", "check", half])
    check(p.returncode == 0 and re.search(r"^invalid\s+3 ", p.stdout, re.M),
          "check counts invalid cases: %r" % p.stdout)
    out3 = os.path.join(TMP, "half.h5")
    p = fpeg(["sweep", half, "-o", out3, "-q"])
    check(p.returncode == 0 and "3 invalid" in p.stdout, "half invalid: %r" % p.stdout)
    if os.path.exists(out3):
        d, _ = datasets(out3)
        names = status_names(out3)
        check([names[v] for v in d["status"][1]] == ["invalid"] * 3 and
              np.all(np.isnan(d["power"][1])), "invalid row")
    # A directory that does not exist: failure (1), naming the journal.
    p = fpeg(["sweep", spec, "-o", os.path.join(TMP, "no", "such", "x.h5"), "-q"])
    check(p.returncode == 1 and "x.h5.partial" in p.stderr,
          "unwritable output: rc %d %r" % (p.returncode, p.stderr))


def test_symlinks():
    """Issue 14 item 3: no temporary or journal file is written through a
    symbolic link; the link's target keeps its contents."""
    section("symlinked tmp and journal")
    spec = write("links.yaml", "model: otto\nparameters: {eta_comb: 0.5}\n"
                 "axes:\n  load: {values: [300, 400]}\n")
    victim = write("victim.txt", "victim: must stay as it is\n")

    def victim_ok(tag):
        with open(victim) as f:
            check(f.read() == "victim: must stay as it is\n",
                  "%s: the link's target was written" % tag)

    # OUT.h5.tmp a link: the run writes only OUT.h5, the link stays a link.
    out = os.path.join(TMP, "links.h5")
    os.symlink(victim, out + ".tmp")
    p = fpeg(["sweep", spec, "-o", out, "-q"])
    check(p.returncode == 0, "symlinked OUT.h5.tmp: rc %d %r" % (p.returncode, p.stderr))
    victim_ok("OUT.h5.tmp")
    check(os.path.islink(out + ".tmp"), "OUT.h5.tmp link left alone")
    check(h5py.is_hdf5(out) and not os.path.islink(out), "OUT.h5 written as a file")
    os.unlink(out + ".tmp")
    # OUT.h5.partial a link, with --force: refused with a clear message,
    # nothing truncated, no output.
    out2 = os.path.join(TMP, "links2.h5")
    os.symlink(victim, out2 + ".partial")
    for extra in (["--force"], ["--resume"], []):
        p = fpeg(["sweep", spec, "-o", out2, "-q"] + extra)
        check(p.returncode == 2 and "links2.h5.partial" in p.stderr and
              ("symbolic link" in p.stderr or not extra),
              "symlinked journal %s: rc %d %r" % (extra, p.returncode, p.stderr))
        victim_ok("OUT.h5.partial %s" % extra)
        check(not os.path.exists(out2), "no output beside a symlinked journal")
    check(os.path.islink(out2 + ".partial"), "journal link left alone")
    # A dangling link as the journal: not created through either.
    gone = os.path.join(TMP, "created_through_link.txt")
    out3 = os.path.join(TMP, "links3.h5")
    os.symlink(gone, out3 + ".partial")
    p = fpeg(["sweep", spec, "-o", out3, "-q", "--force"])
    check(p.returncode == 2 and not os.path.exists(gone),
          "dangling journal link: rc %d %r" % (p.returncode, p.stderr))


def test_check_fig3():
    section("sweep check sweeps/fig3.yaml")
    path = os.path.join(SRC, "sweeps", "fig3.yaml")
    if not check(os.path.exists(path), "sweeps/fig3.yaml exists"):
        return
    with open(path) as f:
        y = yaml.safe_load(f)
    want = 1
    for ax in y["axes"].values():
        want *= int(ax["num"]) if "num" in ax else len(ax["values"])
    p = fpeg(["sweep", "check", path])
    check(p.returncode == 0, "check: rc %d %s" % (p.returncode, p.stderr))
    m = re.search(r"^cases\s+(\d+)$", p.stdout, re.M)
    check(m is not None and int(m.group(1)) == want,
          "case count %s, spec says %d" % (m and m.group(1), want))
    for name in y["axes"]:
        check(re.search(r"^\s+%s\s+%d\s" % (name, y["axes"][name].get("num", 0)),
                        p.stdout, re.M), "dimension line for %s" % name)
    check("(1.2 .. 2 bar)" in p.stdout and "(30 .. 36 mm)" in p.stdout,
          "display units: %s" % p.stdout)
    check(re.search(r"^model\s+otto$", p.stdout, re.M), "model line")
    check(re.search(r"^invalid\s+0$", p.stdout, re.M), "invalid line")
    check(re.search(r"^output\s+fig3\.h5", p.stdout, re.M), "output line")
    check(re.search(r"^estimate\s+\S+ s on \d+ threads? ", p.stdout, re.M),
          "estimate line: %s" % p.stdout)
    check(not os.path.exists(os.path.join(TMP, "fig3.h5")), "check runs nothing")


def test_design():
    section("lhs design")
    n = 40
    spec = write("lhs.yaml",
                 "model: otto\n"
                 "parameters: {eta_comb: 0.5}\n"
                 "design:\n"
                 "  kind: lhs\n"
                 "  samples: %d\n"
                 "  seed: 11\n"
                 "  ranges:\n"
                 "    stroke: {from: 30 mm, to: 38 mm}\n"
                 "    load: {from: 250, to: 700}\n"
                 "    p_intake: {from: 1 bar, to: 1.8 bar}\n" % n)
    out = os.path.join(TMP, "lhs.h5")
    p = fpeg(["sweep", spec, "-o", out, "-q"])
    check(p.returncode == 0, "lhs sweep: %s" % p.stderr)
    if not os.path.exists(out):
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = xr.open_dataset(out, engine="h5netcdf")
        ds.load()
    check(dict(ds.sizes) == {"case": n}, "sizes %s" % dict(ds.sizes))
    ranges = {"stroke": (0.030, 0.038, "m"), "load": (250.0, 700.0, "N s/m"),
              "p_intake": (1e5, 1.8e5, "Pa")}
    for name, (lo, hi, unit) in ranges.items():
        check(name in ds and ds[name].dims == ("case",), "%s over case" % name)
        if name not in ds:
            continue
        v = ds[name].values
        check(ds[name].attrs.get("units") == unit, "%s units" % name)
        check(np.all((v >= lo) & (v <= hi)), "%s in range" % name)
        # Latin hypercube: one sample in each of the n strata.
        strata = np.floor((v - lo) / (hi - lo) * n).astype(int)
        check(sorted(strata.tolist()) == list(range(n)), "%s strata %s" % (name, strata))
    check(ds["power"].dims == ("case",) and ds["status"].dims == ("case",),
          "outputs over case")
    check(ds.attrs.get("kind") == "cases", "kind attribute %r" % ds.attrs.get("kind"))
    k = 17
    r = fpeg(["run", "--json"] + sum([["--set", "%s=%r" % (name, float(ds[name].values[k]))]
                                      for name in ranges], []) + ["--set", "eta_comb=0.5"])
    js = json.loads(r.stdout)
    for name in ("f", "power", "amplitude", "gap"):
        want = js[name]
        got = float(ds[name].values[k])
        check((want is None and not np.isfinite(got)) or
              (want is not None and same_bits(np.float64(got), np.float64(want))),
              "lhs case %d %s: %r vs run %r" % (k, name, got, want))
    ds.close()
    p = subprocess.run(["ncdump", "-h", out], capture_output=True, text=True, timeout=60)
    check("dimensions:\n\tcase = %d ;\n" % n in p.stdout, "ncdump case dimension")


def test_cases_example():
    """sweeps/cases.yaml over sweeps/cases_example.csv (issue 13, 2.9): header
    units, per-cell units (which win) and SI cells; a cell in the wrong
    dimension is an error at its FILE:LINE:COLUMN; implausible bare numbers
    warn (once per column) at theirs, and the sweep still runs."""
    section("cases: sweeps/cases.yaml")
    spec = os.path.join(SRC, "sweeps", "cases.yaml")
    out = os.path.join(TMP, "cases_example.h5")
    p = fpeg(["sweep", spec, "-o", out, "-q", "-f"])
    check(p.returncode == 0 and p.stderr == "", "cases.yaml: %d %s" % (p.returncode, p.stderr))
    if not os.path.exists(out):
        return
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        ds.load()
    mm = 1e-3
    want = {"stroke": [35 * mm, 30 * mm, 3.2e-2, 38 * mm, 33 * mm, 36 * mm],
            "bore": [52.5 * mm, 52.5 * mm, 50 * mm, 55 * mm, 48 * mm, 52.5 * mm],
            "mass": [5.0, 4.5, 5.0, 6.0, 4.5, 5.0],
            "load": [395.0, 500.0, 450.0, 600.0, 350.0, 395.0],
            "p_intake": [1.01325e5, 1.2e5, 1.1e5, 1.0e5, 95e3, 1.3e5]}
    for name, w in want.items():
        got = ds[name].values
        check(ds[name].dims == ("case",) and np.allclose(got, w, rtol=1e-12, atol=0),
              "cases_example %s: %r, want %r" % (name, got.tolist(), w))
    check((ds["status"].values == 0).all(), "cases_example statuses %r" % ds["status"].values)
    # The row with "3.2 cm" under "stroke [mm]" is the case `fpeg run` gives.
    r = fpeg(["run", "--json", "--set", "stroke=3.2cm", "--set", "bore=50mm",
              "--set", "mass=5", "--set", "load=450", "--set", "p_intake=1.1bar",
              "--set", "eta_comb=0.5"])
    js = json.loads(r.stdout)
    for name in ("f", "power", "amplitude", "gap"):
        check(same_bits(np.float64(ds[name].values[2]), np.float64(js[name])),
              "cases_example row 2 %s: %r vs run %r" % (name, ds[name].values[2], js[name]))

    # A cell whose unit is of another dimension: an error at the cell.
    write("unit_cell.csv", "load, stroke [mm]\n200, 30\n300, 3 bar\n")
    bad = write("unit_cell.yaml", "model: otto\ncases: unit_cell.csv\n")
    p = fpeg(["sweep", "check", bad])
    check(p.returncode == 2 and "unit_cell.csv:3:6: stroke: unit 'bar' is a pressure, "
          "but a length is needed" in p.stderr, "unit cell: %d %s" % (p.returncode, p.stderr))
    # Bare numbers that are implausible: one warning per column, exit 0.
    write("bare.csv", "stroke, load, p_intake [bar]\n30, 395, 1.2\n0.031, 400, 1.2\n"
          "32, 410, 1.3\n")
    warn = write("bare.yaml", "model: otto\nparameters:\n  T_intake: 25\n"
                 "  eta_comb: 50 %\ncases: bare.csv\n")
    p = fpeg(["sweep", "check", warn])
    lines = [l for l in p.stderr.splitlines() if "warning:" in l]
    check(p.returncode == 0 and len(lines) == 2, "warnings: %d %s" % (p.returncode, p.stderr))
    check("bare.yaml:3:13: warning: T_intake = 25 K; did you mean 25 degC?" in p.stderr,
          "spec warning: %s" % p.stderr)
    check("bare.csv:2:1: warning: stroke = 30 m; did you mean 30 mm? (and 1 more bare "
          "value in column 'stroke'" in p.stderr, "csv warning: %s" % p.stderr)


ESTIMATE = re.compile(r"^estimate +(\S+)(?: s)? on (\d+) threads? \(measured (all )?([\d,]+) "
                      r"cases? in (\S+) s on (\d+) threads?: ([\d,.e+-]+) cases/s\)$", re.M)


def test_check_estimate():
    """`sweep check` estimates from a measured parallel throughput (issue 11,
    3): the line says what was measured, on the threads asked for, and its
    numbers agree with each other (no assertion on the speed itself)."""
    section("sweep check estimate")
    fig3 = os.path.join(SRC, "sweeps", "fig3.yaml")
    for threads in ("1", "2"):
        p = fpeg(["sweep", "check", fig3, "-T", threads])
        m = ESTIMATE.search(p.stdout)
        if not check(p.returncode == 0 and m, "estimate line (-T %s): %s" % (threads, p.stdout)):
            continue
        total, th, whole, cases, secs, th2, rate = m.groups()
        n = int(re.search(r"^cases\s+(\d+)$", p.stdout, re.M).group(1))
        cases, rate = int(cases.replace(",", "")), float(rate.replace(",", ""))
        check(th == threads and th2 == threads, "threads %s/%s, asked %s" % (th, th2, threads))
        # a sample spread over the list: at most 2048 cases, fewer than fig3's
        check(0 < cases <= min(n, 2048) and whole is None, "sample of %d of %d" % (cases, n))
        check(abs(rate - cases / float(secs)) <= 0.01 * rate + 1,
              "rate %g vs %d cases in %s s" % (rate, cases, secs))
        # "12.3" seconds, or "4:05" / "1:02:03" on a slow machine
        total = sum(float(x) * 60 ** k for k, x in enumerate(reversed(total.split(":"))))
        check(abs(total - n / rate) <= 0.05 + 0.1 * n / rate,
              "estimate %s s vs %d cases at %g cases/s" % (total, n, rate))
    # A spec with few cases is measured whole.
    p = fpeg(["sweep", "check", os.path.join(SRC, "sweeps", "cases.yaml"), "-T", "2"])
    m = ESTIMATE.search(p.stdout)
    check(p.returncode == 0 and m and m.group(3) == "all " and m.group(4) == "6",
          "cases.yaml estimate: %s" % p.stdout)


def test_short_options():
    """-T is --threads, -f --force; -j N, the old --threads, still works with
    a warning (issue 13, 2.11)."""
    section("short options")
    spec = os.path.join(SRC, "sweeps", "cases.yaml")
    a, b = os.path.join(TMP, "short_a.h5"), os.path.join(TMP, "short_b.h5")
    p = fpeg(["sweep", spec, "-o", a, "-T", "1", "-f", "-q"])
    check(p.returncode == 0 and p.stderr == "", "-T 1 -f: %d %s" % (p.returncode, p.stderr))
    p = fpeg(["sweep", spec, "-o", a, "-T", "2", "-q"])
    check(p.returncode == 2 and "--force" in p.stderr, "no -f: %d %s" % (p.returncode, p.stderr))
    p = fpeg(["sweep", spec, "-o", b, "-j", "2", "--force", "-q"])
    check(p.returncode == 0 and "use -T N" in p.stderr, "-j 2: %d %s" % (p.returncode, p.stderr))
    if os.path.exists(a) and os.path.exists(b):
        compare_files("-T 1 vs -j 2", a, b, expect_same_attrs=False)
    p = fpeg(["sweep", "check", spec, "-T", "0"])
    check(p.returncode == 2 and "--threads" in p.stderr, "-T 0: %d %s" % (p.returncode, p.stderr))


def main():
    check(os.path.exists(BIN), "FPEG_BIN %s exists" % BIN)
    test_cases_example()
    test_short_options()
    test_check_estimate()
    tiny = test_cells_equal_fpeg_run()
    if tiny:
        test_xarray(tiny)
    test_threads_identical()
    test_bad_specs()
    test_output_rules()
    test_symlinks()
    test_check_fig3()
    test_design()
    test_interrupt_and_resume()
    section("done")
    if FAILS:
        print("%d FAILED" % len(FAILS))
        sys.exit(1)
    print("test_sweep_cli: all passed")


if __name__ == "__main__":
    main()
