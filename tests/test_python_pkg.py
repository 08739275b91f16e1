#!/usr/bin/python3
"""Tests of the Python package postproc/fpeg (libfpeg through ctypes),
against the fpeg program ($FPEG_BIN):

- fpeg.run equals `fpeg run --json` to 1e-12 relative, every output, on
  every model and cases with units, integrator settings and failures;
- fpeg.trace's trajectory equals the CSV of `fpeg run --trace`;
- fpeg.run_batch equals fpeg.run case by case exactly, and 1 and 2 threads
  give identical arrays; arrays broadcast;
- fpeg.sweep (a spec path, and the same spec as a dict) equals the HDF5 file
  `fpeg sweep` writes, every variable and coordinate;
- fpeg.optimize equals `fpeg optimize --json` (all keys but wall_s);
- errors are exceptions carrying the library's message: an unknown
  parameter with its suggestion, a unit of the wrong kind, a spec error
  FILE:LINE:COLUMN;
- pip installs the package into a temporary target with no index, and the
  installed copy imports and runs.

The library is $FPEG_LIBRARY, else libfpeg.so beside $FPEG_BIN (the build
tree).  Scratch: $FPEG_TEST_TMP.
"""

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

SOURCE_DIR = os.environ.get("FPEG_SOURCE_DIR") or os.path.dirname(
    os.path.dirname(os.path.abspath(__file__)))
POSTPROC = os.path.join(SOURCE_DIR, "postproc")
FPEG_BIN = os.environ.get("FPEG_BIN") or os.path.join(SOURCE_DIR, "build", "fpeg")
PYTHON = "/usr/bin/python3"


def library():
    """The libfpeg.so to test, or None."""
    lib = os.environ.get("FPEG_LIBRARY")
    if lib:
        return lib
    lib = os.path.join(os.path.dirname(os.path.abspath(FPEG_BIN)), "libfpeg.so")
    return lib if os.path.exists(lib) else None


LIBRARY = library()
if LIBRARY:
    os.environ["FPEG_LIBRARY"] = os.path.abspath(LIBRARY)
sys.path.insert(0, POSTPROC)
import fpeg  # noqa: E402

SKIP = None if LIBRARY else (
    "no libfpeg.so beside %s and FPEG_LIBRARY unset: the shared library is "
    "not built" % FPEG_BIN)

RUN_CASES = [
    ("otto", {"eta_comb": "0.5"}),
    ("otto", {"stroke": "30 mm", "eta_comb": "50%", "mass": "4.2 kg"}),
    ("otto", {}),  # the prototype collides
    ("otto", {"load": "3000"}),  # stalls
    ("linear", {"p_intake": "1.6 bar", "stroke": "32 mm"}),
    ("ideal", {"eta_comb": "0.45", "load": "420 N s/m"}),
    ("realgas", {"eta_comb": "0.55", "T_intake": "35 degC"}),
    ("realgas", {"eta_comb": "0.6", "p_intake": "120 kPa"}),
]


def close(a, b, rtol=1e-12):
    if a is None or b is None or (isinstance(a, float) and math.isnan(a)) or \
            (isinstance(b, float) and math.isnan(b)):
        na = a is None or (isinstance(a, float) and math.isnan(a))
        nb = b is None or (isinstance(b, float) and math.isnan(b))
        return na and nb
    return abs(a - b) <= rtol * max(abs(a), abs(b))


class Base(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        if SKIP:
            raise unittest.SkipTest(SKIP)
        base = os.environ.get("FPEG_TEST_TMP")
        if base:
            os.makedirs(base, exist_ok=True)
        cls.tmp = tempfile.mkdtemp(prefix="python_pkg_", dir=base or None)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def cli(self, *args):
        r = subprocess.run([FPEG_BIN] + [str(a) for a in args], capture_output=True,
                           text=True, timeout=300, cwd=self.tmp)
        return r

    def assertSameResult(self, got, want, rtol=1e-12, what=""):
        self.assertEqual(set(got), set(want), what)
        for k, v in want.items():
            if isinstance(v, (int, float)) and not isinstance(v, bool) or v is None:
                g = got[k]
                self.assertTrue(close(None if g is None else float(g),
                                      None if v is None else float(v), rtol),
                                "%s %s: %r vs CLI %r" % (what, k, g, v))
            else:
                self.assertEqual(got[k], v, "%s %s" % (what, k))


class Run(Base):

    def test_run_equals_cli_json(self):
        seen = set()
        for model, params in RUN_CASES:
            args = ["run", "--model", model, "--json"]
            for k, v in params.items():
                args += ["--set", "%s=%s" % (k, v)]
            r = self.cli(*args)
            self.assertEqual(r.returncode, 0, r.stderr)
            want = json.loads(r.stdout)
            got = fpeg.run(model=model, **params)
            self.assertSameResult(got, want, what="%s %s" % (model, params))
            seen.add(got["status"])
        self.assertTrue({"ok", "collision", "stalled"} <= seen, seen)

    def test_trace_equals_cli_csv(self):
        for model, params in (("otto", {"eta_comb": "0.5"}), ("otto", {}),
                              ("linear", {"stroke": "32 mm"})):
            path = os.path.join(self.tmp, "trace_%s.csv" % model)
            args = ["run", "--model", model, "--json", "--trace", path]
            for k, v in params.items():
                args += ["--set", "%s=%s" % (k, v)]
            r = self.cli(*args)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(path) as fh:
                rows = [l for l in fh.read().splitlines()
                        if l and not l.startswith("#")]
            self.assertEqual(rows[0], "t,x,v,p_l,p_r")
            want = np.array([[float(c) for c in l.split(",")] for l in rows[1:]])
            got = fpeg.trace(model=model, **params)
            self.assertSameResult({k: v for k, v in got.items() if k != "trace"},
                                  json.loads(r.stdout), what="trace %s" % model)
            table = np.column_stack([got["trace"][c] for c in fpeg.core.TRACE_COLUMNS])
            self.assertEqual(table.shape, want.shape, model)
            np.testing.assert_array_equal(table, want)  # %.17g round-trips

    def test_numbers_are_si_and_integrator_settings(self):
        r = self.cli("run", "--set", "stroke=0.031", "--set", "eta_comb=0.5",
                     "--steps-per-cycle", "400", "--json")
        want = json.loads(r.stdout)
        got = fpeg.run(stroke=0.031, eta_comb=0.5, steps_per_cycle=400)
        self.assertSameResult(got, want, what="steps_per_cycle 400")
        got2 = fpeg.run(stroke=0.031, eta_comb=0.5, integrator={"steps_per_cycle": 400})
        self.assertEqual(got, got2)
        self.assertNotEqual(got["f"], fpeg.run(stroke=0.031, eta_comb=0.5)["f"])

    def test_outputs_follow_the_model(self):
        self.assertIn("T_max", fpeg.run(model="realgas", eta_comb=0.5))
        self.assertNotIn("T_max", fpeg.run(model="otto", eta_comb=0.5))
        self.assertEqual(fpeg.MODELS, ["linear", "ideal", "otto", "realgas"])
        self.assertIn("stroke", fpeg.PARAMETERS)
        self.assertEqual(fpeg.STATUSES[2], "collision")

    def test_errors_carry_the_library_message(self):
        with self.assertRaises(fpeg.FpegInputError) as cm:
            fpeg.run(strok="30 mm")
        self.assertEqual(str(cm.exception),
                         "unknown parameter 'strok' (did you mean 'stroke'?)")
        self.assertEqual(cm.exception.code_name, "FPEG_EINVAL")
        self.assertIsInstance(cm.exception, ValueError)
        r = self.cli("run", "--set", "stroke=30 kg")
        self.assertEqual(r.returncode, 2)
        with self.assertRaises(fpeg.FpegInputError) as cm:
            fpeg.run(stroke="30 kg")
        # the CLI's message, less its "fpeg: run: " prefix
        self.assertEqual("fpeg: run: %s" % cm.exception, r.stderr.strip().splitlines()[0])
        with self.assertRaises(fpeg.FpegInputError) as cm:
            fpeg.run(model="ottto")
        self.assertIn("unknown model 'ottto'", str(cm.exception))
        with self.assertRaises(fpeg.FpegInputError) as cm:
            fpeg.run(steps_per_cycle=2.5)
        self.assertIn("steps_per_cycle", str(cm.exception))
        with self.assertRaises(fpeg.FpegInputError) as cm:
            fpeg.run(steps_per_cycle=-4)
        self.assertIn("steps_per_cycle", str(cm.exception))

    def test_invalid_case_is_a_status_with_a_reason(self):
        got = fpeg.run(bore=-0.05)
        self.assertEqual(got["status"], "invalid")
        self.assertIn("bore", fpeg.check_params(bore=-0.05))
        self.assertEqual(fpeg.check_params(eta_comb=0.5), "")


class Batch(Base):

    def test_batch_equals_single_runs_and_threads(self):
        mass = np.linspace(3.1, 8.3, 21)
        load = np.array([[250.0], [395.0], [900.0], [3000.0]])  # broadcast 4 x 21
        b1 = fpeg.run_batch(model="otto", mass=mass, load=load, eta_comb=0.5,
                            threads=1)
        b2 = fpeg.run_batch(model="otto", mass=mass, load=load, eta_comb=0.5,
                            threads=2)
        self.assertEqual(b1["status"].shape, (4, 21))
        for k in b1:
            np.testing.assert_array_equal(b1[k], b2[k], err_msg=k)
        self.assertGreater(len(set(b1["status"].ravel().tolist())), 1)
        for i in (0, 2, 3):
            for j in (0, 7, 20):
                one = fpeg.run(model="otto", mass=float(mass[j]),
                               load=float(load[i, 0]), eta_comb=0.5)
                self.assertEqual(fpeg.STATUSES[b1["status"][i, j]], one["status"])
                for k, v in one.items():
                    if k in ("model", "status"):
                        continue
                    a = b1[k][i, j]
                    self.assertTrue(a == v or (math.isnan(a) and math.isnan(v)),
                                    "%s[%d,%d] %r vs %r" % (k, i, j, a, v))

    def test_batch_units_and_errors(self):
        b = fpeg.run_batch(model="linear", stroke="32 mm", p_intake=[1.2e5, 1.6e5])
        one = fpeg.run(model="linear", stroke="32 mm", p_intake="1.6 bar")
        self.assertEqual(b["f_n"][1], one["f_n"])
        with self.assertRaises(fpeg.FpegInputError) as cm:
            fpeg.run_batch(masss=[1.0, 2.0])
        self.assertIn("did you mean 'mass'", str(cm.exception))


SWEEP_SPEC = """\
title: "test_python_pkg: a small otto grid"
model: otto
parameters:
  eta_comb: 0.6
axes:
  p_intake: {from: 1.0 bar, to: 2.0 bar, num: 5}
  stroke:   {from: 30 mm,   to: 36 mm,   num: 4}
output: unused.h5
"""

SWEEP_DICT = {
    "title": "test_python_pkg: a small otto grid",
    "model": "otto",
    "parameters": {"eta_comb": 0.6},
    "axes": {"p_intake": {"from": "1.0 bar", "to": "2.0 bar", "num": 5},
             "stroke": {"from": "30 mm", "to": "36 mm", "num": 4}},
}


class Sweep(Base):

    def assertSameDataset(self, ds, path):
        import h5py
        with h5py.File(path, "r") as f:
            names = [k for k in f if isinstance(f[k], h5py.Dataset)]
            self.assertEqual(sorted(names), sorted(map(str, ds.variables)))
            for k in names:
                np.testing.assert_array_equal(ds[k].values, f[k][()], err_msg=k)
                self.assertEqual(ds[k].attrs.get("units"),
                                 f[k].attrs["units"].decode()
                                 if "units" in f[k].attrs else None, k)
            self.assertEqual(ds.attrs["model"], f.attrs["model"].decode())

    def test_sweep_equals_cli_file(self):
        spec = os.path.join(self.tmp, "small.yaml")
        with open(spec, "w") as fh:
            fh.write(SWEEP_SPEC)
        cli_out = os.path.join(self.tmp, "cli.h5")
        r = self.cli("sweep", spec, "-o", cli_out)
        self.assertEqual(r.returncode, 0, r.stderr)
        ds = fpeg.sweep(spec, threads=2)
        self.assertEqual(dict(ds.sizes), {"p_intake": 5, "stroke": 4})
        self.assertSameDataset(ds, cli_out)
        self.assertIn(2, ds["status"].values)  # collisions at high pressure
        self.assertIn(0, ds["status"].values)
        # the dict form and a kept output file give the same
        kept = os.path.join(self.tmp, "py.h5")
        ds2 = fpeg.sweep(SWEEP_DICT, output=kept, threads=1)
        self.assertTrue(os.path.exists(kept))
        self.assertSameDataset(ds2, cli_out)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "unused.h5")))
        # a variable named load: ds["load"], not ds.load (the Dataset method)
        ds3 = fpeg.sweep({"model": "linear",
                          "axes": {"load": {"values": [200, 395, 600]}}})
        self.assertEqual(list(ds3["load"].values), [200.0, 395.0, 600.0])
        self.assertTrue(callable(ds3.load))

    def test_spec_errors(self):
        spec = os.path.join(self.tmp, "bad.yaml")
        with open(spec, "w") as fh:
            fh.write("model: otto\naxes:\n  strok: {from: 30 mm, to: 36 mm, num: 3}\n")
        r = self.cli("sweep", spec, "-o", os.path.join(self.tmp, "bad.h5"))
        self.assertEqual(r.returncode, 2)
        with self.assertRaises(fpeg.FpegInputError) as cm:
            fpeg.sweep(spec)
        self.assertEqual(str(cm.exception), r.stderr.strip().splitlines()[0])
        self.assertTrue(str(cm.exception).startswith(spec + ":3:3: "), cm.exception)
        self.assertIn("did you mean 'stroke'", str(cm.exception))
        with self.assertRaises(fpeg.FpegInputError):
            fpeg.sweep({"model": "otto", "optimize": {"maximize": "power"}})
        with self.assertRaises(TypeError):
            fpeg.sweep(42)


OPT_SPEC = """\
model: otto
parameters: {eta_comb: 0.5}
optimize:
  maximize: power
  variables:
    load:   {from: 200, to: 1200}
    stroke: {from: 28 mm, to: 40 mm}
  constraints:
    gap: {min: 1 mm}
  starts: 2
  max_evals: 160
  seed: 3
"""


class Optimize(Base):

    def test_optimize_equals_cli_json(self):
        spec = os.path.join(self.tmp, "opt.yaml")
        with open(spec, "w") as fh:
            fh.write(OPT_SPEC)
        out = os.path.join(self.tmp, "cli_opt.h5")
        r = self.cli("optimize", spec, "-o", out, "--json", "--threads", "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        want = json.loads(r.stdout)
        kept = os.path.join(self.tmp, "py_opt.h5")
        got = fpeg.optimize(spec, output=kept, threads=1, history=True)
        self.assertTrue(want["feasible"])
        hist = got.pop("history")
        for d in (got, want):
            d.pop("wall_s")
        self.assertEqual(got.pop("output"), kept)
        want.pop("output")
        self.assertEqual(set(got), set(want))
        for k, v in want.items():
            if isinstance(v, dict):
                self.assertSameResult(got[k], v, rtol=0, what=k)
            elif isinstance(v, float):
                self.assertEqual(got[k], v, k)
            else:
                self.assertEqual(got[k], v, k)
        self.assertEqual(len(hist["objective"]), want["evaluations"])
        self.assertEqual(hist["stroke"][want["eval"]], want["best"]["stroke"])
        self.assertTrue(os.path.exists(kept))
        # a dict spec is the same problem
        import yaml
        got2 = fpeg.optimize(yaml.safe_load(OPT_SPEC), threads=2)
        self.assertEqual(got2["best"], want["best"])
        self.assertIsNone(got2["output"])

    def test_optimize_errors(self):
        with self.assertRaises(fpeg.FpegInputError) as cm:
            fpeg.optimize({"model": "otto", "optimize": {
                "maximize": "powr", "variables": {"load": {"from": 1, "to": 2}}}})
        self.assertIn("powr", str(cm.exception))


class Install(Base):

    def test_pip_install_into_a_target(self):
        src = os.path.join(self.tmp, "src")
        shutil.copytree(POSTPROC, src, ignore=shutil.ignore_patterns(
            "__pycache__", "build", "*.egg-info"))  # the source tree stays clean
        target = os.path.join(self.tmp, "target")
        r = subprocess.run([PYTHON, "-m", "pip", "install", "--no-index",
                            "--no-build-isolation", "--no-deps", "--quiet",
                            "--target", target, src],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertTrue(os.path.isfile(os.path.join(target, "fpeg", "__init__.py")))
        self.assertTrue(os.path.isfile(os.path.join(target, "fpegplot", "cli.py")))
        code = ("import fpeg, json; r = fpeg.run(model='otto', stroke='30 mm', "
                "eta_comb=0.5); print(json.dumps([fpeg.__file__, r['status'], r['f']]))")
        env = dict(os.environ, PYTHONPATH=target)
        r = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True,
                           timeout=120, env=env, cwd=self.tmp)
        self.assertEqual(r.returncode, 0, r.stderr)
        path, status, f = json.loads(r.stdout)
        self.assertTrue(path.startswith(target), path)
        self.assertEqual(status, "ok")
        self.assertEqual(f, fpeg.run(model="otto", stroke="30 mm", eta_comb=0.5)["f"])
        # without FPEG_LIBRARY, and nowhere to look: one line naming the variable
        env.pop("FPEG_LIBRARY")
        env["LD_LIBRARY_PATH"] = ""
        r = subprocess.run([PYTHON, "-c", "import fpeg; fpeg.run()"],
                           capture_output=True, text=True, timeout=120, env=env,
                           cwd=self.tmp)
        if r.returncode == 0:
            self.skipTest("a libfpeg.so is installed system-wide")
        self.assertIn("FPEG_LIBRARY", r.stderr.strip().splitlines()[-1])

    def test_library_found_from_the_build_tree(self):
        build_lib = os.path.join(SOURCE_DIR, "build", "libfpeg.so")
        if not os.path.exists(build_lib):
            self.skipTest("no %s" % build_lib)
        env = {k: v for k, v in os.environ.items() if k != "FPEG_LIBRARY"}
        env["PYTHONPATH"] = POSTPROC
        r = subprocess.run([PYTHON, "-c", "import fpeg; print(fpeg.library_path())"],
                           capture_output=True, text=True, timeout=120, env=env)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(os.path.realpath(r.stdout.strip()), os.path.realpath(build_lib))


if __name__ == "__main__":
    unittest.main(verbosity=2)
