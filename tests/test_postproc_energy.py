#!/usr/bin/python3
"""fpeg-plot energy: where a case's fuel energy goes, from `fpeg run --json`
and from one cell of a sweep over a sub-model choice (the real binary,
FPEG_BIN).  Runs under Debian's /usr/bin/python3 through CTest."""

import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

SOURCE_DIR = os.environ.get("FPEG_SOURCE_DIR") or os.path.dirname(
    os.path.dirname(os.path.abspath(__file__)))
TOOL = os.path.join(SOURCE_DIR, "postproc", "fpeg-plot")
BIN = os.environ.get("FPEG_BIN")
PYTHON = "/usr/bin/python3"

LOSSES = ["--model", "realgas", "--set", "eta_comb=0.5", "--set",
          "heat_transfer=hohenberg", "--set", "f_coulomb=80N", "--set",
          "generator=circuit", "--set", "l_coil=10mH"]


def plot(*args, cwd=None):
    return subprocess.run([PYTHON, TOOL, "energy"] + list(args), cwd=cwd,
                          capture_output=True, text=True)


def shares(stdout):
    """{label: (W, %)} from the tool's table."""
    out = {}
    for line in stdout.splitlines():
        m = re.match(r"\s*(.+?)\s+(-?[0-9.]+) W\s+(-?[0-9.]+) %$", line)
        if m:
            out[m.group(1).strip()] = (float(m.group(2)), float(m.group(3)))
    return out


class Energy(unittest.TestCase):
    def setUp(self):
        self.assertTrue(BIN, "FPEG_BIN must name the fpeg binary")
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_run_json(self):
        case = subprocess.run([BIN, "run"] + LOSSES + ["--json"], check=True,
                              capture_output=True, text=True).stdout
        path = os.path.join(self.dir, "case.json")
        with open(path, "w") as f:
            f.write(case)
        d = json.loads(case)
        r = plot(path, "-o", os.path.join(self.dir, "e.png"))
        self.assertEqual(r.returncode, 0, r.stderr)
        s = shares(r.stdout)
        fuel = 2 * d["f"] * d["q_comb"]
        self.assertAlmostEqual(s["fuel heat rate 2 f Q"][0], fuel, delta=0.01)
        parts = ["wall heat", "exhaust", "friction", "copper", "load"]
        self.assertAlmostEqual(sum(s[p][1] for p in parts), 100.0, delta=0.3)
        self.assertAlmostEqual(s["load"][0], d["power"], delta=0.01)
        self.assertAlmostEqual(s["wall heat"][0], d["p_wall"], delta=0.01)
        with open(os.path.join(self.dir, "e.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")

    def test_sweep_cell_by_choice_name(self):
        spec = os.path.join(self.dir, "s.yaml")
        with open(spec, "w") as f:
            f.write("model: realgas\nparameters:\n  eta_comb: 0.5\n"
                    "  ignition_gap: 10 mm\n  heat_transfer: hohenberg\n"
                    "axes:\n  combustion: {values: [instant, wiebe]}\n"
                    "  mass: {values: [4, 5]}\n")
        h5 = os.path.join(self.dir, "s.h5")
        subprocess.run([BIN, "sweep", spec, "-o", h5, "-q"], check=True)
        r = plot(h5, "--select", "combustion=wiebe", "mass=5kg", "-o",
                 os.path.join(self.dir, "w.png"))
        self.assertEqual(r.returncode, 0, r.stderr)
        one = subprocess.run(
            [BIN, "run", "--model", "realgas", "--set", "eta_comb=0.5",
             "--set", "ignition_gap=10mm", "--set", "heat_transfer=hohenberg",
             "--set", "combustion=wiebe", "--set", "mass=5", "--json"],
            check=True, capture_output=True, text=True).stdout
        d = json.loads(one)
        self.assertAlmostEqual(shares(r.stdout)["load"][0], d["power"], delta=0.01)
        bad = plot(h5, "--select", "combustion=wibe", "mass=5")
        self.assertEqual(bad.returncode, 2)
        self.assertIn("not one of instant, wiebe", bad.stderr)
        need = plot(h5, "--select", "combustion=wiebe")
        self.assertEqual(need.returncode, 2)
        self.assertIn("--select mass=VALUE is needed", need.stderr)

    def test_map_selects_a_choice_by_name(self):
        spec = os.path.join(self.dir, "m.yaml")
        with open(spec, "w") as f:
            f.write("model: realgas\nparameters:\n  eta_comb: 0.5\naxes:\n"
                    "  heat_transfer: {values: [none, hohenberg]}\n"
                    "  mass: {values: [4, 5]}\n  load: {values: [300, 400]}\n")
        h5 = os.path.join(self.dir, "m.h5")
        subprocess.run([BIN, "sweep", spec, "-o", h5, "-q"], check=True)
        r = subprocess.run([PYTHON, TOOL, "map", h5, "--var", "p_wall", "--x",
                            "mass", "--y", "load", "--select",
                            "heat_transfer=hohenberg", "-o",
                            os.path.join(self.dir, "m.png")],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("heat_transfer = hohenberg", r.stdout)

    def test_stalled_case(self):
        case = subprocess.run(
            [BIN, "run", "--model", "realgas", "--set", "eta_comb=0.5",
             "--set", "combustion=wiebe", "--json"],
            check=True, capture_output=True, text=True).stdout
        path = os.path.join(self.dir, "stalled.json")
        with open(path, "w") as f:
            f.write(case)
        r = plot(path, "-o", os.path.join(self.dir, "x.png"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("status stalled", r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
