#!/usr/bin/python3
"""Tests of postproc/fpeg-plot, the plotting and summary tool.

Runs under Debian's /usr/bin/python3 (h5py, xarray, matplotlib) through CTest,
or by hand:  /usr/bin/python3 tests/test_postproc.py

The synthetic files are written here with h5py in the layout fpeg writes
(netCDF-4 compatible: dimension scales attached, creation order tracked).
Their values are chosen so every number a test asserts is known in advance.
RealFpegOutputs also runs the tool on files the real `fpeg` binary writes
(FPEG_BIN); it skips, saying why, when the binary cannot make them yet.
"""

import contextlib
import hashlib
import io
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

SOURCE_DIR = os.environ.get("FPEG_SOURCE_DIR") or os.path.dirname(
    os.path.dirname(os.path.abspath(__file__)))
POSTPROC = os.path.join(SOURCE_DIR, "postproc")
TOOL = os.path.join(POSTPROC, "fpeg-plot")
PYTHON = "/usr/bin/python3"
sys.path.insert(0, POSTPROC)

from fpegplot import cli, files, units  # noqa: E402
from fpegplot import map as fmap  # noqa: E402

PNG_SIZE = (1200, 900)  # 8 x 6 in at 150 dpi

STATUS_MEANINGS = "ok not_converged collision stalled nonfinite invalid out_of_range"
OK, NOT_CONVERGED, COLLISION, STALLED = 0, 1, 2, 3
OUTPUT_UNITS = {
    "f_n": "Hz", "f_air": "Hz", "f_d": "Hz", "zeta": "1", "f": "Hz",
    "x_tdc_r": "m", "x_tdc_l": "m", "amplitude": "m", "cr_eff": "1", "gap": "m",
    "p_max": "Pa", "v_max": "m/s", "power": "W", "efficiency": "1",
    "cycles": "1", "t_conv": "s", "dp_comb": "Pa", "q_comb": "J",
}
CLOSED_FORM = ("f_n", "f_air", "f_d", "zeta", "dp_comb", "q_comb")


# ---------------------------------------------------------------------------
# Synthetic fpeg files


def linear_model(p0, ls, m, d=0.0525, cr=13.0, gamma=1.3, c=395.0, t0=298.15):
    """MODEL.md's closed forms (prototype values by default)."""
    a = math.pi * d * d / 4
    lc = ls / cr
    m_air = p0 * a * ls / (287.05 * t0)
    q = 44e6 * m_air / 14.7
    dp = (gamma - 1) * q / (a * lc)
    k = 2 * gamma * p0 * a / ls + dp * a * gamma * lc ** gamma / ls ** (gamma + 1)
    f_n = math.sqrt(k / m) / (2 * math.pi)
    f_air = math.sqrt(2 * gamma * p0 * a / (ls * m)) / (2 * math.pi)
    zeta = c / (2 * math.sqrt(k * m))
    return {"f_n": f_n, "f_air": f_air, "zeta": zeta,
            "f_d": f_n * math.sqrt(1 - zeta * zeta), "dp_comb": dp, "q_comb": q}


def synthetic_power(p0, ls, m):
    """A power field that grows with intake pressure and stroke [W]."""
    return 1000.0 * (p0 / 1e5) ** 1.5 * (ls / 0.035) * math.sqrt(5.0 / m)


GRID_AXES = (
    ("p_intake", [1.2e5, 1.4e5, 1.6e5, 1.8e5, 2.0e5], "Pa", "intake pressure"),
    ("stroke", [0.030, 0.032, 0.034, 0.036], "m",
     "distance from mid-stroke to each head"),
    ("mass", [4.0, 5.0, 8.0], "kg", "moving mass"),
)


def grid_status(p0, ls, m):
    """Statuses of the synthetic grid: collisions at high pressure and long
    stroke, a stalled row, one case that did not converge."""
    if p0 >= 1.8e5 and ls >= 0.034:
        return COLLISION
    if p0 == 1.2e5 and ls == 0.030:
        return STALLED
    if p0 == 1.2e5 and ls == 0.036 and m == 8.0:
        return NOT_CONVERGED
    return OK


def _root_attrs(f, kind, model="otto"):
    f.attrs["Conventions"] = "CF-1.8"
    f.attrs["title"] = "synthetic %s file for test_postproc" % kind
    f.attrs["source"] = "test_postproc.py (fpeg 0.1.0 layout)"
    f.attrs["history"] = "written by tests/test_postproc.py"
    f.attrs["model"] = model
    f.attrs["spec"] = "model: %s\n" % model
    f.attrs["spec_sha256"] = hashlib.sha256(f.attrs["spec"].encode()).hexdigest()
    f.attrs["steps_per_cycle"] = np.int32(400)
    f.attrs["rtol"] = 1e-6
    f.attrs["threads"] = np.int32(2)
    f.attrs["kind"] = kind


def _status_var(f, name, data, dims):
    ds = f.create_dataset(name, data=np.asarray(data, dtype=np.int8))
    ds.attrs["long_name"] = "case status"
    ds.attrs["flag_values"] = np.arange(7, dtype=np.int8)
    ds.attrs["flag_meanings"] = STATUS_MEANINGS
    for i, d in enumerate(dims):
        ds.dims[i].attach_scale(f[d])
    return ds


def _output_var(f, name, data, dims):
    ds = f.create_dataset(name, data=np.asarray(data, dtype=np.float64))
    ds.attrs["units"] = OUTPUT_UNITS[name]
    ds.attrs["long_name"] = units.OUTPUTS[name][1]
    for i, d in enumerate(dims):
        ds.dims[i].attach_scale(f[d])
    return ds


def _case_outputs(p0, ls, m, status):
    """Every output of one synthetic case (NaN where its status leaves it
    undefined, the closed forms always)."""
    lm = linear_model(p0, ls, m)
    out = dict(lm)
    amp = 0.8 * ls
    out.update({
        "f": lm["f_d"], "x_tdc_r": amp, "x_tdc_l": -amp, "amplitude": amp,
        "cr_eff": ls / (ls - amp), "gap": ls - amp, "p_max": 60e5 * p0 / 1e5,
        "v_max": 2 * math.pi * lm["f_d"] * amp, "power": synthetic_power(p0, ls, m),
        "efficiency": 0.31 * p0 / 2e5, "cycles": 40.0, "t_conv": 40.0 / lm["f_d"],
    })
    if status == NOT_CONVERGED:
        out["power"] = 99999.0  # finite but must not count as the maximum
    elif status != OK:
        for k in out:
            if k not in CLOSED_FORM:
                out[k] = math.nan
    return out


def make_grid_file(path, axes=GRID_AXES, status_fn=grid_status, model="otto"):
    """A sweep grid file (kind "grid").  Returns {output: array, "status": array}."""
    names = [a[0] for a in axes]
    shape = tuple(len(a[1]) for a in axes)
    data = {k: np.full(shape, np.nan) for k in OUTPUT_UNITS}
    status = np.zeros(shape, dtype=np.int8)
    for idx in np.ndindex(*shape):
        vals = dict(zip(names, (axes[i][1][j] for i, j in enumerate(idx))))
        p0 = vals.get("p_intake", 101325.0)
        ls = vals.get("stroke", 0.035)
        m = vals.get("mass", 5.0)
        st = status_fn(p0, ls, m)
        status[idx] = st
        for k, v in _case_outputs(p0, ls, m, st).items():
            data[k][idx] = v
    with h5py.File(path, "w", track_order=True) as f:
        _root_attrs(f, "grid", model)
        for name, values, unit, long_name in axes:
            ds = f.create_dataset(name, data=np.asarray(values, dtype=np.float64))
            ds.attrs["units"] = unit
            ds.attrs["long_name"] = long_name
            ds.make_scale(name)
        for k in OUTPUT_UNITS:
            _output_var(f, k, data[k], names)
        _status_var(f, "status", status, names)
    data["status"] = status
    return data


def make_cases_file(path, n=40, seed=7, vary_mass=False):
    """A case list (kind "cases"): p_intake and stroke (and mass) sampled at
    random.  Returns (p_intake, stroke, power, status) arrays."""
    rng = np.random.default_rng(seed)
    p0 = rng.uniform(1.2e5, 2.0e5, n)
    ls = rng.uniform(0.030, 0.036, n)
    mass = rng.uniform(3.0, 8.0, n) if vary_mass else np.full(n, 5.0)
    status = np.where((p0 > 1.85e5) & (ls > 0.0345), COLLISION, OK).astype(np.int8)
    outs = [_case_outputs(p, s, m, st) for p, s, m, st in zip(p0, ls, mass, status)]
    with h5py.File(path, "w", track_order=True) as f:
        _root_attrs(f, "cases")
        c = f.create_dataset("case", data=np.arange(n, dtype=np.int64))
        c.attrs["long_name"] = "case number"
        c.make_scale("case")
        varied = [("p_intake", p0, "Pa", "intake pressure"),
                  ("stroke", ls, "m", "distance from mid-stroke to each head")]
        if vary_mass:
            varied.append(("mass", mass, "kg", "moving mass"))
        for name, values, unit, long_name in varied:
            ds = f.create_dataset(name, data=values)
            ds.attrs["units"] = unit
            ds.attrs["long_name"] = long_name
            ds.dims[0].attach_scale(c)
        for k in OUTPUT_UNITS:
            _output_var(f, k, [o[k] for o in outs], ["case"])
        _status_var(f, "status", status, ["case"])
    power = np.array([o["power"] for o in outs])
    return p0, ls, power, status


def make_opt_file(path, starts=3, per_start=12, with_best=True):
    """An optimizer file: maximise power over p_intake and stroke subject to
    gap >= 9.5 mm (which some evaluations miss).  Returns the evaluations as a dict of arrays."""
    rng = np.random.default_rng(11)
    n = starts * per_start
    start = np.repeat(np.arange(starts), per_start).astype(np.int32)
    p0 = rng.uniform(1.2e5, 2.0e5, n)
    ls = rng.uniform(0.030, 0.036, n)
    power = np.array([synthetic_power(p, s, 5.0) for p, s in zip(p0, ls)])
    gap = 0.012 - 0.2 * (ls - 0.030) - 2.5e-8 * (p0 - 1.2e5)
    status = np.zeros(n, np.int8)
    status[[5, 17]] = COLLISION
    objective = power.copy()
    objective[status != OK] = math.nan
    feasible = ((gap >= 0.0095) & (status == OK)).astype(np.int8)
    ev = {"start": start, "eval_index": np.arange(n, dtype=np.int32), "p_intake": p0,
          "stroke": ls, "objective": objective, "feasible": feasible,
          "status": status, "constraint_gap": gap}
    with h5py.File(path, "w", track_order=True) as f:
        _root_attrs(f, "optimize")
        f.attrs["objective"] = "power"
        f.attrs["sense"] = "maximize"
        f.attrs["variables"] = "p_intake stroke"
        g = f.create_group("eval", track_order=True)
        e = g.create_dataset("eval", data=np.arange(n, dtype=np.int32))
        e.make_scale("eval")
        attrs = {"p_intake": ("Pa", "intake pressure"),
                 "stroke": ("m", "distance from mid-stroke to each head"),
                 "objective": ("W", "electrical power"),
                 "constraint_gap": ("m", "closest approach of a piston to its head")}
        for name, values in ev.items():
            ds = g.create_dataset(name, data=values)
            if name in attrs:
                ds.attrs["units"], ds.attrs["long_name"] = attrs[name]
            ds.dims[0].attach_scale(e)
        if with_best:
            ok = np.nonzero(feasible == 1)[0]
            b = ok[np.argmax(objective[ok])]
            best = f.create_group("best")
            for name, value in (("p_intake", p0[b]), ("stroke", ls[b]),
                                ("power", power[b]), ("gap", gap[b])):
                best.attrs[name] = float(value)
            ref = f.create_group("best_refined")
            for name, value in (("p_intake", p0[b]), ("stroke", ls[b]),
                                ("power", power[b] * 0.999), ("gap", gap[b])):
                ref.attrs[name] = float(value)
            ev["best"] = int(b)
    return ev


def make_trace_csv(path, model="otto", f=16.0, amp=0.028, t_end=0.5, n=1000,
                   pressures=True):
    """A trace as fpeg run --trace writes it: x = amp (1 - e^(-t/tau)) cos(2 pi f t)."""
    t = np.linspace(0.0, t_end, n)
    env = amp * (1 - np.exp(-t / 0.05))
    w = 2 * math.pi * f
    x = env * np.cos(w * t)
    v = np.gradient(x, t)
    with open(path, "w") as fh:
        fh.write("# model: %s\n# fpeg 0.1.0\n# params: stroke=0.035 mass=5\n" % model)
        fh.write("t,x,v,p_l,p_r\n")
        for i in range(n):
            pl = "%.6g" % (1e5 * (1 + 10 * (x[i] + amp) / 0.07)) if pressures else "nan"
            pr = "%.6g" % (1e5 * (1 + 10 * (amp - x[i]) / 0.07)) if pressures else "nan"
            fh.write("%.9g,%.9g,%.9g,%s,%s\n" % (t[i], x[i], v[i], pl, pr))
    return t, x, v


def make_measured_csv(path, f=16.5, amp=0.027, n=120):
    """Measured data in ms and mm, with a little noise."""
    rng = np.random.default_rng(3)
    t = np.linspace(0.2, 0.5, n)
    x = amp * np.cos(2 * math.pi * f * t) + rng.normal(0, 2e-4, n)
    with open(path, "w") as fh:
        fh.write("# Jia et al. 2016, digitised\n")
        fh.write("t [ms],x [mm]\n")
        for a, b in zip(t, x):
            fh.write("%.4f,%.4f\n" % (a * 1e3, b * 1e3))
    return t, x


# ---------------------------------------------------------------------------
# Helpers


def png_size(path):
    """(width, height) from a PNG's IHDR chunk."""
    with open(path, "rb") as fh:
        head = fh.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        raise AssertionError("%s is not a PNG" % path)
    return struct.unpack(">II", head[16:24])


def run_tool(*args, cwd=None):
    """Runs fpeg-plot as a user would; returns the CompletedProcess."""
    return subprocess.run([PYTHON, TOOL] + [str(a) for a in args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def run_inproc(*args):
    """Runs fpeg-plot's main() here (faster); returns (status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = cli.main([str(a) for a in args])
        except SystemExit as exc:  # argparse
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def sha(path):
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


class Scratch(unittest.TestCase):
    """A scratch directory per test class with the synthetic files in it."""

    @classmethod
    def setUpClass(cls):
        base = os.environ.get("FPEG_TEST_TMP")
        if base:
            os.makedirs(base, exist_ok=True)
        cls.tmp = tempfile.mkdtemp(prefix="postproc_", dir=base or None)
        cls.grid = os.path.join(cls.tmp, "fig3.h5")
        cls.grid_data = make_grid_file(cls.grid)
        cls.cases = os.path.join(cls.tmp, "cases.h5")
        cls.cases_data = make_cases_file(cls.cases)
        cls.opt = os.path.join(cls.tmp, "opt.h5")
        cls.opt_data = make_opt_file(cls.opt)
        cls.trace = os.path.join(cls.tmp, "otto.csv")
        make_trace_csv(cls.trace)
        cls.trace2 = os.path.join(cls.tmp, "realgas.csv")
        make_trace_csv(cls.trace2, model="realgas", f=15.2, amp=0.026)
        cls.measured = os.path.join(cls.tmp, "jia2016.csv")
        make_measured_csv(cls.measured)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def out(self, name):
        return os.path.join(self.tmp, name)

    def assertPng(self, path, size=PNG_SIZE):
        self.assertTrue(os.path.isfile(path), path)
        self.assertGreater(os.path.getsize(path), 5000, path)
        self.assertEqual(png_size(path), size)


# ---------------------------------------------------------------------------
# Tests


class EveryCommandRuns(Scratch):
    """Each subcommand as a user runs it: a subprocess under /usr/bin/python3."""

    def test_map_default_output_name_in_cwd(self):
        r = run_tool("map", self.grid, cwd=self.tmp)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("wrote fig3_map_f_n.png", r.stdout)
        # mass was not selected: fixed at its first value and said so
        self.assertIn("mass fixed at 4 kg", r.stdout)
        self.assertPng(self.out("fig3_map_f_n.png"))

    def test_map_cases_and_pdf(self):
        out = self.out("cases_power.pdf")
        r = run_tool("map", self.cases, "--var", "power", "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out, "rb") as fh:
            self.assertEqual(fh.read(5), b"%PDF-")

    def test_trace_with_compare(self):
        out = self.out("fig4.png")
        r = run_tool("trace", self.trace, "--compare", self.measured, "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("wrote %s" % out, r.stdout)
        self.assertPng(out)

    def test_phase_two_files(self):
        r = run_tool("phase", self.trace, self.trace2, "--format", "svg", cwd=self.tmp)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(self.out("otto_phase.svg")) as fh:
            self.assertIn("<svg", fh.read(2000))

    def test_opt(self):
        out = self.out("opt_history.png")
        r = run_tool("opt", self.opt, "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertPng(out)
        b = self.opt_data["best"]
        self.assertIn("best design", r.stdout)
        m = re.search(r"power\s*=\s*([\d.]+) kW", r.stdout)
        self.assertIsNotNone(m, r.stdout)
        p_best = synthetic_power(self.opt_data["p_intake"][b],
                                 self.opt_data["stroke"][b], 5.0)
        self.assertAlmostEqual(float(m.group(1)), p_best / 1e3, delta=5e-4 * p_best / 1e3)

    def test_summary_grid(self):
        r = run_tool("summary", self.grid)
        self.assertEqual(r.returncode, 0, r.stderr)
        self._check_grid_summary(r.stdout)

    def _check_grid_summary(self, text):
        st = self.grid_data["status"]
        counts = {name: int(np.count_nonzero(st == i))
                  for i, name in enumerate(STATUS_MEANINGS.split())}
        self.assertEqual(counts, {"ok": 44, "not_converged": 1, "collision": 12,
                                  "stalled": 3, "nonfinite": 0, "invalid": 0,
                                  "out_of_range": 0})
        for name, n in counts.items():
            self.assertRegex(text, r"(?m)^\s+%s\s+%d$" % (name, n))
        self.assertRegex(text, r"(?m)^cases:\s+60$")
        self.assertRegex(text, r"(?m)^kind:\s+grid$")
        self.assertRegex(text, r"(?m)^model:\s+otto$")
        self.assertRegex(text, r"p_intake\s+intake pressure\s+1\.2 \.\. 2 bar\s+5 values")
        self.assertRegex(text, r"stroke\s+.*30 \.\. 36 mm\s+4 values")
        # maximum power of the ok cases: 2 bar, 32 mm, 4 kg (the not_converged
        # case holds 99999 W and collisions are NaN: neither may count)
        m = re.search(r"max power:\s+([\d.]+) kW at p_intake = ([\d.]+) bar, "
                      r"stroke = ([\d.]+) mm, mass = ([\d.]+) kg", text)
        self.assertIsNotNone(m, text)
        expect = synthetic_power(2.0e5, 0.032, 4.0)
        self.assertAlmostEqual(float(m.group(1)), expect / 1e3, delta=1e-5 * expect)
        self.assertEqual([float(g) for g in m.groups()[1:]], [2.0, 32.0, 4.0])

    def test_summary_opt_and_cases(self):
        rc, text, err = run_inproc("summary", self.opt)
        self.assertEqual(rc, 0, err)
        self.assertRegex(text, r"(?m)^kind:\s+optimize$")
        self.assertRegex(text, r"(?m)^evaluations:\s+36$")
        self.assertRegex(text, r"(?m)^starts:\s+3$")
        n_feas = int(self.opt_data["feasible"].sum())
        self.assertRegex(text, r"(?m)^feasible:\s+%d$" % n_feas)
        self.assertRegex(text, r"(?m)^failed:\s+2 ")
        self.assertRegex(text, r"(?m)^\s+collision\s+2$")
        b = self.opt_data["best"]
        m = re.search(r"stroke\s*=\s*([\d.]+) mm", text)
        self.assertAlmostEqual(float(m.group(1)), self.opt_data["stroke"][b] * 1e3,
                               delta=1e-3)
        rc, text, err = run_inproc("summary", self.cases)
        self.assertEqual(rc, 0, err)
        p0, ls, power, status = self.cases_data
        self.assertRegex(text, r"(?m)^cases:\s+40$")
        self.assertRegex(text, r"(?m)^\s+collision\s+%d$" % int((status == 2).sum()))
        i = int(np.nanargmax(np.where(status == 0, power, np.nan)))
        m = re.search(r"max power:\s+([\d.]+) kW at case (\d+) \(p_intake = ([\d.]+) bar",
                      text)
        self.assertIsNotNone(m, text)
        self.assertEqual(int(m.group(2)), i)
        self.assertAlmostEqual(float(m.group(1)), power[i] / 1e3, delta=1e-5 * power[i])
        self.assertAlmostEqual(float(m.group(3)), p0[i] / 1e5, delta=1e-5 * p0[i] / 1e5)


class MapFigure(Scratch):
    """The map's Matplotlib objects: units in the labels, the right slice,
    status shading named with counts."""

    def test_labels_carry_display_units(self):
        fig, ax, cbar = fmap.build_map(self.grid, var="f_n", x="p_intake", y="stroke",
                                       select={"mass": "5kg"})
        self.assertEqual(ax.get_xlabel(), "intake pressure [bar]")
        self.assertEqual(ax.get_ylabel(), "distance from mid-stroke to each head [mm]")
        self.assertEqual(cbar.ax.get_ylabel(), "linearised natural frequency [Hz]")
        # the axes span the grid's cells in display units: half a grid step
        # beyond the first and last values, so edge cells show whole
        np.testing.assert_allclose(ax.get_xlim(), (1.1, 2.1), rtol=1e-12)
        np.testing.assert_allclose(ax.get_ylim(), (29.0, 37.0), rtol=1e-12)
        self.assertIn("mass = 5 kg", ax.get_title())

    def test_selected_slice_is_the_one_drawn(self):
        # f_n scales as 1/sqrt(m): the colour range must be the mass = 8 kg
        # slice's (selected as 7.9 kg: nearest grid value), not 4 or 5 kg's
        f_n = self.grid_data["f_n"]
        for text, k in (("7900g", 2), ("4.2", 0)):
            report = []
            _, _, cbar = fmap.build_map(self.grid, var="f_n", select={"mass": text},
                                        report=report)
            lo, hi = f_n[:, :, k].min(), f_n[:, :, k].max()
            levels = np.asarray(cbar.mappable.levels)
            self.assertLessEqual(levels[0], lo)
            self.assertGreaterEqual(levels[-1], hi)
            self.assertLess(levels[-1] - levels[0], 1.5 * (hi - lo) + 1.0)
            self.assertTrue(any("nearest" in line for line in report), report)

    def test_status_legend_counts(self):
        fig, ax, cbar = fmap.build_map(self.grid, var="power", select={"mass": "5kg"})
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        # in the mass = 5 kg slice: 4 collisions, 1 stalled, nothing else
        self.assertEqual(sorted(texts), ["collision (4 cells)", "stalled (1 cell)"])
        self.assertEqual(cbar.ax.get_ylabel(), "electrical power [kW]")

    def test_other_display_units(self):
        _, ax, cbar = fmap.build_map(self.grid, var="efficiency", x="stroke", y="mass",
                                     select={"p_intake": "1.4bar"})
        self.assertEqual(cbar.ax.get_ylabel(),
                         "electrical power over fuel heat rate [%]")
        self.assertEqual(ax.get_ylabel(), "moving mass [kg]")
        self.assertIn("p_intake = 1.4 bar", ax.get_title())
        _, _, cbar = fmap.build_map(self.grid, var="p_max", select={"mass": "5"})
        self.assertEqual(cbar.ax.get_ylabel(), "peak cylinder pressure [bar]")
        # 1-D: a line plot, no colour bar
        path = self.out("line.h5")
        make_grid_file(path, axes=GRID_AXES[:1])
        _, ax, cbar = fmap.build_map(path, var="power")
        self.assertIsNone(cbar)
        self.assertEqual(ax.get_xlabel(), "intake pressure [bar]")
        self.assertEqual(ax.get_ylabel(), "electrical power [kW]")

    def test_small_power_in_watts(self):
        path = self.out("small.h5")
        axes = (("load", [100.0, 200.0, 300.0], "N s/m", "generator load force coefficient"),
                ("stroke", [0.030, 0.033], "m", "distance from mid-stroke to each head"))
        make_grid_file(path, axes=axes, status_fn=lambda p, s, m: OK)
        with h5py.File(path, "a") as f:
            f["power"][...] = f["power"][...] / 10.0  # about 100 W
        _, ax, cbar = fmap.build_map(path, var="power", x="load", y="stroke")
        self.assertEqual(cbar.ax.get_ylabel(), "electrical power [W]")
        self.assertEqual(ax.get_xlabel(), "generator load force coefficient [N s/m]")
        self.assertIsNone(ax.get_legend())  # every case ok: nothing to shade

    def test_cases_map(self):
        _, ax, cbar = fmap.build_map(self.cases, var="f_n")
        self.assertEqual(ax.get_xlabel(), "intake pressure [bar]")
        self.assertEqual(ax.get_ylabel(), "distance from mid-stroke to each head [mm]")
        self.assertEqual(cbar.ax.get_ylabel(), "linearised natural frequency [Hz]")
        n_coll = int((self.cases_data[3] == COLLISION).sum())
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        self.assertEqual(texts, ["collision (%d case%s)" % (n_coll, "" if n_coll == 1 else "s")])
        # two varied parameters: triangulated contours
        from matplotlib.tri import TriContourSet
        self.assertIsInstance(cbar.mappable, TriContourSet)
        # a third one varies too: a scatter only, and the user is told why
        path = self.out("cases3.h5")
        make_cases_file(path, vary_mass=True)
        report = []
        _, ax, cbar = fmap.build_map(path, var="f_n", x="stroke", y="mass", report=report)
        self.assertNotIsInstance(cbar.mappable, TriContourSet)
        self.assertEqual(ax.get_ylabel(), "moving mass [kg]")
        self.assertTrue(any("(p_intake)" in line for line in report), report)

    def test_netcdf4_engine_reads_the_same_file(self):
        a = files.open_dataset(self.grid, engines=("h5netcdf",))
        b = files.open_dataset(self.grid, engines=("netcdf4",))
        self.assertEqual(list(a["f_n"].dims), ["p_intake", "stroke", "mass"])
        self.assertEqual(list(b["f_n"].dims), ["p_intake", "stroke", "mass"])
        np.testing.assert_array_equal(a["power"].values, b["power"].values)


class Units(unittest.TestCase):

    def test_parse_value(self):
        cases = (("5kg", "kg", 5.0), ("5000 g", "kg", 5.0), ("1.5bar", "Pa", 1.5e5),
                 ("150 kPa", "Pa", 1.5e5), ("30mm", "m", 0.030), ("0.035", "m", 0.035),
                 ("25degC", "K", 298.15), ("395 N s/m", "N s/m", 395.0),
                 ("2.5e-3 m", "m", 2.5e-3))
        for text, unit, want in cases:
            self.assertAlmostEqual(units.parse_value(text, unit, "t"), want,
                                   delta=1e-12 * abs(want), msg=text)
        with self.assertRaisesRegex(Exception, "'bar' is a pressure, but mass is in kg"):
            units.parse_value("1.5bar", "kg", "--select mass=1.5bar", "mass")
        with self.assertRaisesRegex(Exception, "unknown unit 'furlong'"):
            units.parse_value("3 furlong", "m", "x")

    def test_display_units(self):
        self.assertEqual(units.display_for("W", "power", [950.0]).unit, "W")
        self.assertEqual(units.display_for("W", "power", [1000.0]).unit, "kW")
        d = units.display_for("Pa", "p_intake")
        self.assertEqual((d.unit, d.fmt(151987.5)), ("bar", "1.52 bar"))
        self.assertEqual(units.display_for("1", "efficiency").fmt(0.3125), "31.25 %")
        self.assertEqual(units.display_for("m", "stroke").fmt(0.035), "35 mm")

    def test_period_estimate(self):
        t = np.linspace(0, 1, 4001)
        x = 0.03 * np.sin(2 * math.pi * 17.3 * t)
        self.assertAlmostEqual(1 / files.period_estimate(t, x), 17.3, delta=0.01)


class BadInput(Scratch):
    """Bad input: exit status 2 and a one-line message naming the thing."""

    def assertBad(self, args, *needles):
        rc, out, err = run_inproc(*args)
        self.assertEqual(rc, 2, (args, out, err))
        self.assertEqual(len(err.strip().splitlines()), 1, err)
        for n in needles:
            self.assertIn(n, err)
        return err

    def test_as_a_subprocess(self):
        r = run_tool("map", self.out("nope.h5"))
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stderr.strip(),
                         "fpeg-plot: map: file '%s' does not exist" % self.out("nope.h5"))
        before = sha(self.grid)
        r = run_tool("map", self.grid, "-o", self.grid)
        self.assertEqual(r.returncode, 2)
        self.assertIn("refusing to write the plot over the input file", r.stderr)
        self.assertEqual(sha(self.grid), before)

    def test_help_and_usage_errors(self):
        for cmd in cli.COMMANDS:
            rc, out, err = run_inproc(cmd, "--help")
            self.assertEqual(rc, 0, err)
            self.assertIn("usage: fpeg-plot %s" % cmd, out)
            self.assertIn("examples:", out)
        rc, out, err = run_inproc("map")
        self.assertEqual(rc, 2)
        self.assertIn("file", err)
        rc, out, err = run_inproc("plot", self.grid)
        self.assertEqual(rc, 2)
        self.assertIn("'plot'", err)

    def test_unknown_variable(self):
        err = self.assertBad(("map", self.grid, "--var", "powr"),
                             "variable 'powr' is not in %s" % self.grid,
                             "did you mean 'power'?")
        self.assertIn("f_n, f_air", err)

    def test_unknown_axis_and_select(self):
        self.assertBad(("map", self.grid, "--x", "strok"), "'strok'",
                       "did you mean 'stroke'?")
        self.assertBad(("map", self.grid, "--y", "power"), "'power' is not a dimension")
        self.assertBad(("map", self.grid, "--select", "load=400"),
                       "--select 'load' is not an axis", "p_intake, stroke, mass")
        self.assertBad(("map", self.grid, "--select", "mass=1.5bar"), "'bar'", "mass")
        self.assertBad(("map", self.grid, "--select", "p_intake=1bar"), "p_intake",
                       "x axis")
        self.assertBad(("map", self.grid, "--select", "mass"), "NAME=VALUE")
        self.assertBad(("map", self.grid, "--x", "stroke", "--y", "stroke"),
                       "both 'stroke'")

    def test_corrupt_and_wrong_files(self):
        bad = self.out("corrupt.h5")
        with open(bad, "wb") as fh:
            fh.write(b"\x89HDF\r\n\x1a\n" + os.urandom(600))
        self.assertBad(("map", bad), "cannot read '%s'" % bad)
        self.assertBad(("summary", bad), bad)
        self.assertBad(("opt", bad), bad)
        self.assertBad(("opt", self.grid), "not an optimizer file")
        self.assertBad(("map", self.opt), "optimizer file")
        self.assertBad(("map", self.tmp), "is a directory")

    def test_trace_inputs(self):
        bad = self.out("notrace.csv")
        with open(bad, "w") as fh:
            fh.write("# model: otto\ntime,pos\n0,1\n")
        self.assertBad(("trace", bad), "column 't' is not in %s" % bad)
        bad2 = self.out("badrow.csv")
        with open(bad2, "w") as fh:
            fh.write("t,x,v\n0,0.01,0\n0.001,abc,0\n")
        self.assertBad(("phase", bad2), "%s:3: 'abc'" % bad2)
        self.assertBad(("trace", self.trace, "--compare", self.out("none.csv")),
                       "none.csv")
        self.assertBad(("trace", self.trace, "-o", self.measured, "--compare",
                        self.measured), "refusing", self.measured)
        self.assertBad(("trace", self.trace, "-o", self.out("x.jpg")), "'jpg'")
        self.assertBad(("trace", self.trace, "-o", self.out("x.png"), "--format", "pdf"),
                       "--format is pdf")


class TraceData(Scratch):

    def test_measured_units_converted(self):
        t, x = make_measured_csv(self.out("m.csv"))
        tr = files.read_measured(self.out("m.csv"))
        np.testing.assert_allclose(tr["t"], t, atol=1e-7)
        np.testing.assert_allclose(tr["x"], x, atol=1e-7)

    def test_trace_axes_and_legend(self):
        from fpegplot import phase, trace
        fig, ax = trace.build_trace(self.trace, self.measured)
        self.assertEqual(ax.get_xlabel(), "time [ms]")
        self.assertEqual(ax.get_ylabel(), "displacement x [mm]")
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        self.assertEqual(len(labels), 3)
        self.assertEqual(labels[2], "head, x = \u00b1stroke")  # stroke, no min_clearance
        f = float(re.search(r"f = ([\d.]+) Hz", labels[0]).group(1))
        self.assertAlmostEqual(f, 16.0, delta=0.05)
        self.assertIn("jia2016.csv", labels[1])
        # the line is the trace in mm against ms
        xd, yd = ax.get_lines()[0].get_data()
        self.assertAlmostEqual(float(np.max(xd)), 500.0, places=6)
        self.assertAlmostEqual(float(np.max(np.abs(yd))), 28.0, delta=0.3)
        fig, ax = phase.build_phase([self.trace, self.trace2], cycles=2)
        self.assertEqual(ax.get_xlabel(), "displacement x [mm]")
        self.assertEqual(ax.get_ylabel(), "velocity v [m/s]")
        self.assertEqual([t.get_text() for t in ax.get_legend().get_texts()],
                         ["otto", "realgas", "head, x = \u00b1stroke"])
        # the last two cycles of the 16 Hz trace: 2 / 16 s of 0.5 s
        n = len(ax.get_lines()[0].get_xdata())
        self.assertAlmostEqual(n / 1000.0, 2 / 16.0 / 0.5, delta=0.01)


class RealFpegOutputs(Scratch):
    """fpeg-plot on files the real fpeg binary writes (FPEG_BIN, always set
    under CTest; the class skips only when run by hand without it).  A binary
    that fails to write them fails these tests."""

    REAL_SWEEP_SPEC = """\
title: "test_postproc: a tiny linear grid"
model: linear
axes:
  p_intake: {from: 1.2 bar, to: 2.0 bar, num: 3}
  stroke:   {from: 30 mm,   to: 36 mm,   num: 4}
output: real_sweep.h5
"""

    def fpeg(self, *args, timeout=120):
        exe = os.environ.get("FPEG_BIN")
        if not exe or not os.access(exe, os.X_OK):
            self.skipTest("FPEG_BIN is not set to an fpeg binary")
        return subprocess.run([exe] + [str(a) for a in args], capture_output=True,
                              text=True, timeout=timeout, cwd=self.tmp)

    def test_real_trace(self):
        import json
        path = self.out("real_trace.csv")
        r = self.fpeg("run", "--model", "otto", "--set", "eta_comb=0.5", "--json",
                      "--trace", path)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.exists(path), "no trace written")
        res = json.loads(r.stdout)
        self.assertEqual(res["status"], "ok", r.stdout)
        rc, out, err = run_inproc("trace", path, "-o", self.out("real_trace.png"))
        self.assertEqual(rc, 0, err)
        self.assertPng(self.out("real_trace.png"))
        # the trace's own period is the limit-cycle frequency fpeg reports
        from fpegplot import phase, trace
        fig, ax = trace.build_trace(path)
        legend = ax.get_legend().get_texts()[0].get_text()
        self.assertTrue(legend.startswith("fpeg otto (f = "), legend)
        f = float(re.search(r"f = ([\d.]+) Hz", legend).group(1))
        self.assertAlmostEqual(f, res["f"], delta=0.01)
        # the last cycle of the phase portrait spans the reported turning
        # points and peak speed (to the trace's sampling)
        fig, ax = phase.build_phase([path], cycles=1)
        x, v = ax.get_lines()[0].get_data()
        self.assertAlmostEqual(x.max(), res["x_tdc_r"] * 1e3, delta=0.05)
        self.assertAlmostEqual(x.min(), res["x_tdc_l"] * 1e3, delta=0.05)
        self.assertAlmostEqual(np.abs(v).max(), res["v_max"], delta=0.01 * res["v_max"])
        self.assertEqual(ax.get_legend().get_texts()[0].get_text(), "otto")

    def test_real_sweep(self):
        spec = self.out("real.yaml")
        with open(spec, "w") as fh:
            fh.write(self.REAL_SWEEP_SPEC)
        path = self.out("real_sweep.h5")
        r = self.fpeg("sweep", spec, "-o", path)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.exists(path), "no sweep file written")
        rc, text, err = run_inproc("summary", path)
        self.assertEqual(rc, 0, err)
        self.assertRegex(text, r"(?m)^cases:\s+12$")
        self.assertRegex(text, r"(?m)^model:\s+linear$")
        self.assertRegex(text, r"p_intake\s+intake pressure\s+1\.2 \.\. 2 bar\s+3 values")
        self.assertRegex(text, r"stroke\s+.*30 \.\. 36 mm\s+4 values")
        _, ax, cbar = fmap.build_map(path, var="f_n", x="p_intake", y="stroke")
        self.assertEqual(ax.get_xlabel(), "intake pressure [bar]")
        self.assertIn("[mm]", ax.get_ylabel())
        self.assertIn("[Hz]", cbar.ax.get_ylabel())
        with h5py.File(path, "r") as f:
            f_n = f["f_n"][()]
        levels = np.asarray(cbar.mappable.levels)
        self.assertLessEqual(levels[0], f_n.min())
        self.assertGreaterEqual(levels[-1], f_n.max())


    REAL_OPT_SPEC = """\
model: otto
parameters: {eta_comb: 0.5}
optimize:
  maximize: power
  variables:
    load:   {from: 200, to: 900}
    stroke: {from: 30 mm, to: 40 mm}
  constraints:
    gap: {min: 3 mm}
  starts: 2
  max_evals: 120
  seed: 3
"""

    def test_real_optimize(self):
        import json
        spec = self.out("real_opt.yaml")
        with open(spec, "w") as fh:
            fh.write(self.REAL_OPT_SPEC)
        path = self.out("real_opt.h5")
        r = self.fpeg("optimize", spec, "-o", path, "--json")
        self.assertEqual(r.returncode, 0, r.stderr)
        best = json.loads(r.stdout)
        rc, out, err = run_inproc("opt", path, "-o", self.out("real_opt.png"))
        self.assertEqual(rc, 0, err)
        self.assertPng(self.out("real_opt.png"))
        rc, text, err = run_inproc("summary", path)
        self.assertEqual(rc, 0, err)
        self.assertRegex(text, r"(?m)^kind:\s+optimize$")
        # the plotted best-so-far line ends at the optimum fpeg reported
        with h5py.File(path, "r") as f:
            obj = f["objective"][()]
            feas = f["feasible"][()].astype(bool)
        self.assertAlmostEqual(np.nanmax(obj[feas]), best["outputs"]["power"],
                               delta=1e-9 * best["outputs"]["power"])

    def test_real_otto_map_statuses(self):
        spec = self.out("otto.yaml")
        with open(spec, "w") as fh:
            fh.write("""\
model: otto
parameters: {eta_comb: 0.7}
axes:
  p_intake: {from: 1.0 bar, to: 1.6 bar, num: 4}
  load:     {from: 250, to: 900, num: 5}
""")
        path = self.out("otto.h5")
        r = self.fpeg("sweep", spec, "-o", path)
        self.assertEqual(r.returncode, 0, r.stderr)
        with h5py.File(path, "r") as f:
            status = f["status"][()]
        n_coll = int((status == 2).sum())
        self.assertGreater(n_coll, 0, "the spec should have collided cells")
        rc, out, err = run_inproc("map", path, "--var", "power", "-o",
                                  self.out("otto_power.png"))
        self.assertEqual(rc, 0, err)
        self.assertPng(self.out("otto_power.png"))
        _, ax, cbar = fmap.build_map(path, var="power", x="p_intake", y="load")
        legend = " ".join(t.get_text() for t in ax.get_legend().get_texts())
        self.assertIn("collision (%d cell" % n_coll, legend)


# ---------------------------------------------------------------------------
# Issue 13's rough edges


def render_rgb(fig):
    """The figure as an (h, w, 3) uint8 array, drawn by Agg."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy(), canvas.get_renderer()


def white_pixels_inside(fig, ax, exclude=()):
    """Pure-white pixels inside the axes' plot area, leaving out the
    bounding boxes of `exclude` (legend, labels) and a 2-pixel frame."""
    rgb, renderer = render_rgb(fig)
    h = rgb.shape[0]
    white = np.all(rgb >= 253, axis=2)
    keep = np.zeros_like(white)
    bb = ax.get_window_extent(renderer)
    x0, x1 = int(math.ceil(bb.x0)) + 2, int(math.floor(bb.x1)) - 2
    y0, y1 = h - int(math.floor(bb.y1)) + 2, h - int(math.ceil(bb.y0)) - 2
    keep[y0:y1, x0:x1] = True
    for artist in exclude:
        eb = artist.get_window_extent(renderer)
        keep[max(0, h - int(eb.y1) - 2):h - int(eb.y0) + 2,
             max(0, int(eb.x0) - 2):int(eb.x1) + 2] = False
    return int(np.count_nonzero(white & keep)), int(np.count_nonzero(keep))


class RoughEdges(Scratch):
    """Issue 13, section 2: items 3-7, 12."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        # a map whose spec fixed parameters (as fpeg writes them)
        cls.fixed = os.path.join(cls.tmp, "fixed.h5")
        make_grid_file(cls.fixed)
        with h5py.File(cls.fixed, "a") as f:
            f.attrs["spec"] = ("model: otto\nparameters:\n  eta_comb: 0.5\n"
                               "  bore: 52.5 mm\naxes: {}\n")
        cls.collided = os.path.join(cls.tmp, "collided.csv")
        make_trace_csv(cls.collided)
        with open(cls.collided) as fh:
            text = fh.read().replace("# params: stroke=0.035 mass=5",
                                     "# params: stroke=0.035 mass=5 "
                                     "min_clearance=0.0005")
        with open(cls.collided, "w") as fh:
            fh.write(text + "# status: collision\n")

    # item 3
    def test_status_map_is_categorical_with_a_legend(self):
        fig, ax, cbar = fmap.build_map(self.grid, var="status", select={"mass": "8kg"})
        self.assertIsNone(cbar, "a status code has no colour scale")
        self.assertEqual(ax.collections[0].__class__.__name__, "QuadMesh")
        self.assertFalse([c for c in ax.collections if "Contour" in type(c).__name__],
                         "no contours of an integer code")
        codes = np.array([[grid_status(p, l, 8.0) for p in GRID_AXES[0][1]]
                          for l in GRID_AXES[1][1]])
        names = STATUS_MEANINGS.split()
        want = ["%s (%d cell%s)" % (names[c], n, "" if n == 1 else "s")
                for c, n in zip(*np.unique(codes, return_counts=True))]
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        self.assertEqual(legend, want)  # ok, not_converged, collision, stalled
        # each cell is coloured by its status: one colour per status
        mesh = ax.collections[0]
        colors = mesh.to_rgba(mesh.get_array()).reshape(codes.shape + (4,))
        for c in np.unique(codes):
            cell = colors[codes == c]
            self.assertTrue(np.all(cell == cell[0]), names[c])
        self.assertEqual(len({tuple(colors[codes == c][0]) for c in np.unique(codes)}),
                         len(np.unique(codes)))

    def test_status_map_through_the_command(self):
        rc, out, err = run_inproc("map", self.grid, "--var", "status",
                                  "-o", self.out("status.png"))
        self.assertEqual(rc, 0, err)
        self.assertPng(self.out("status.png"))
        self.assertIn("map: ok: ", out)  # the ok count is reported too
        self.assertIn("map: collision: 4 cells", out)

    def test_status_of_a_case_list(self):
        _, ax, cbar = fmap.build_map(self.cases, var="status")
        self.assertIsNone(cbar)
        codes = self.cases_data[3]
        names = STATUS_MEANINGS.split()
        want = ["%s (%d case%s)" % (names[c], n, "" if n == 1 else "s")
                for c, n in zip(*np.unique(codes, return_counts=True))]
        self.assertEqual([t.get_text() for t in ax.get_legend().get_texts()], want)
        self.assertEqual(sum(len(c.get_offsets()) for c in ax.collections), len(codes))

    # item 4
    def test_fill_covers_every_cell_up_to_the_hatched_ones(self):
        for var in ("power", "f_n"):
            fig, ax, cbar = fmap.build_map(self.grid, var=var,
                                           select={"mass": "5kg"})
            excl = [ax.get_legend()] + [t for t in ax.texts]
            white, area = white_pixels_inside(fig, ax, excl)
            self.assertEqual(white, 0, "%s: %d of %d pixels in the plot are white"
                             % (var, white, area))

    def test_fill_matches_the_contour_bands(self):
        fig, ax, cbar = fmap.build_map(self.grid, var="power", select={"mass": "5kg"})
        mesh = [c for c in ax.collections if type(c).__name__ == "QuadMesh"][0]
        data = np.ma.masked_invalid(
            [[synthetic_power(p, l, 5.0) / 1e3 for p in GRID_AXES[0][1]]
             for l in GRID_AXES[1][1]])
        np.testing.assert_allclose(mesh.get_array().reshape(data.shape), data,
                                   rtol=1e-12)
        # the cells span the axes exactly
        xe = mesh.get_coordinates()[0, :, 0]
        np.testing.assert_allclose((xe[0], xe[-1]), ax.get_xlim(), rtol=1e-12)

    # item 5
    def test_opt_history_readable(self):
        from fpegplot import opt as optmod
        fig, ax, opt = optmod.build_opt(self.opt)
        best = [l for l in ax.get_lines() if l.get_label() == "best feasible so far"]
        self.assertEqual(len(best), 1, "one best-so-far line")
        # the best-so-far line is one monotone step over every evaluation
        yb = best[0].get_ydata()
        self.assertEqual(len(yb), len(self.opt_data["objective"]))
        self.assertTrue(np.all(np.diff(yb[np.isfinite(yb)]) >= 0))
        # the text is beside the plot, not over the data
        self.assertFalse([t for t in ax.texts if "best design" in t.get_text()])
        side = [a for a in fig.axes if a is not ax]
        texts = [t for a in side for t in a.texts if "best design" in t.get_text()]
        self.assertEqual(len(texts), 1)
        _, renderer = render_rgb(fig)
        tb = texts[0].get_window_extent(renderer)
        self.assertGreater(tb.x0, ax.get_window_extent(renderer).x1)
        # the y range is the data's (failures are ticks on the axis)
        y = self.opt_data["objective"] / 1e3
        lo, hi = np.nanmin(y), np.nanmax(y)
        ylo, yhi = ax.get_ylim()
        self.assertGreater(ylo, lo - 0.1 * (hi - lo))
        self.assertLess(yhi, hi + 0.1 * (hi - lo))
        # each start is told apart in the legend
        legend = [t.get_text() for a in side if a.get_legend()
                  for t in a.get_legend().get_texts()]
        for sid in range(3):
            self.assertIn("start %d (12)" % sid, legend)

    def test_opt_history_sample_and_starts_apart(self):
        path = self.out("opt_sample.h5")
        make_opt_file(path, starts=3, per_start=12)
        with h5py.File(path, "a") as f:  # the first start is the global sample
            st = f["eval/start"][()]
            st[st == 0] = -1
            f["eval/start"][...] = st
        from fpegplot import opt as optmod
        fig, ax, _ = optmod.build_opt(path)
        side = [a for a in fig.axes if a is not ax][0]
        legend = [t.get_text() for t in side.get_legend().get_texts()]
        self.assertIn("global sample (12)", legend)
        self.assertNotIn("start -1", " ".join(legend))
        labels = [t.get_text() for t in ax.texts]
        self.assertIn("Sobol sample", labels)

    # item 6
    def test_title_names_fixed_parameters_and_source(self):
        _, ax, _ = fmap.build_map(self.fixed, var="f_n", select={"mass": "5kg"})
        title = ax.get_title()
        self.assertIn("eta_comb = 50 %", title)
        self.assertIn("bore = 52.5 mm", title)
        self.assertIn("mass = 5 kg", title)
        self.assertIn("closed form", title)
        self.assertNotIn("model otto", title)
        _, ax, _ = fmap.build_map(self.fixed, var="power", select={"mass": "5kg"})
        self.assertIn("model otto", ax.get_title())
        self.assertIn("eta_comb = 50 %", ax.get_title())

    # item 7
    def test_trace_of_a_collided_run(self):
        from fpegplot import phase, trace
        fig, ax = trace.build_trace(self.collided)
        self.assertIn("status: collision", ax.get_title())
        ys = sorted(l.get_ydata()[0] for l in ax.get_lines()
                    if len(set(l.get_ydata())) == 1 and l.get_ydata()[0] != 0.0
                    and len(l.get_ydata()) == 2)
        np.testing.assert_allclose(ys, [-35.0, -34.5, 34.5, 35.0], rtol=1e-12)
        self.assertLess(ax.get_ylim()[0], -35.0)
        self.assertGreater(ax.get_ylim()[1], 35.0)
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        self.assertIn("run ended: collision", labels)
        fig, ax = phase.build_phase([self.collided, self.trace])
        self.assertIn("collision", ax.get_title())
        xs = sorted(l.get_xdata()[0] for l in ax.get_lines()
                    if len(set(l.get_xdata())) == 1 and l.get_xdata()[0] != 0.0
                    and len(l.get_xdata()) == 2)
        # both traces have the same stroke: one set of heads
        np.testing.assert_allclose(xs, [-35.0, -34.5, 34.5, 35.0], rtol=1e-12)

    def test_trace_reads_status_after_the_data(self):
        tr = files.read_trace(self.collided)
        self.assertEqual(tr.meta.get("status"), "collision")
        self.assertEqual(tr.meta.get("model"), "otto")

    # item 12
    def test_no_numpy_says_which_python(self):
        # -S: no site directories, so Debian's numpy is out of reach
        r = subprocess.run([PYTHON, "-S", TOOL, "summary", self.grid],
                           capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 1)
        self.assertNotIn("Traceback", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn("cannot import numpy", r.stderr)
        self.assertIn("python3-numpy", r.stderr)
        msg = cli.missing_module_message(ModuleNotFoundError("x", name="numpy"),
                                         executable="/opt/other/bin/python3",
                                         script="/src/postproc/fpeg-plot")
        self.assertIn("run it with /usr/bin/python3 (/usr/bin/python3 "
                      "/src/postproc/fpeg-plot ...)", msg)
        self.assertIsNone(cli.missing_module_message(
            ModuleNotFoundError("x", name="no_such_module")))

    def test_no_numpy_under_the_path_python(self):
        other = shutil.which("python3")
        if not other or os.path.realpath(other) == os.path.realpath(PYTHON):
            self.skipTest("python3 on PATH is %s" % other)
        if subprocess.run([other, "-c", "import numpy"], capture_output=True).returncode == 0:
            self.skipTest("%s imports numpy" % other)
        r = subprocess.run([other, TOOL, "summary", self.grid], capture_output=True,
                           text=True, timeout=60)
        self.assertEqual(r.returncode, 1)
        self.assertNotIn("Traceback", r.stderr)
        self.assertIn("run it with /usr/bin/python3", r.stderr)

    def test_broken_pipe_is_quiet(self):
        p = subprocess.Popen([PYTHON, TOOL, "summary", self.grid],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        p.stdout.close()  # the reader is gone before anything is written
        rc = p.wait(timeout=120)
        err = p.stderr.read().decode()
        p.stderr.close()
        self.assertEqual(err, "")
        self.assertEqual(rc, 141)  # as if killed by SIGPIPE, like cat
        r = subprocess.run("'%s' '%s' summary '%s' | head -1" % (PYTHON, TOOL, self.grid),
                           shell=True, capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0)
        self.assertEqual(r.stderr, "")
        self.assertTrue(r.stdout.startswith("file:"), r.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
