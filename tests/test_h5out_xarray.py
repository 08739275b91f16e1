"""The sweep files written by src/h5out.c open as labelled grids in xarray
(h5netcdf and netcdf4 engines, warnings as errors) and in ncdump.

The files come from tests/test_h5out.c: this test runs that program (next to
its own scratch dir, in the tests build dir) with its scratch dir as the
fixture dir; if the program is missing it falls back to the fixtures the C
test leaves in the tests build dir.  Expected values follow the C test's
fixture_value(); names, units and statuses are read from the public headers
so they cannot drift from the library.
"""
import os
import re
import subprocess
import sys
import warnings

import h5py
import numpy as np
import xarray as xr

# The engines' modules are imported here, outside the warnings-as-errors
# blocks: Debian's netCDF4 build warns at import about numpy's ABI (numpy
# filters that warning itself), which says nothing about our files.
import h5netcdf  # noqa: F401
import netCDF4  # noqa: F401
from fpeg_testlib import FAILS, check


def source_dir():
    d = os.environ.get("FPEG_SOURCE_DIR")
    if d:
        return d
    return os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def header_lists():
    """Outputs (name, dim), dim -> SI unit, status names, from the headers."""
    inc = os.path.join(source_dir(), "include", "fpeg")
    with open(os.path.join(inc, "engine.h")) as f:
        engine = f.read()
    with open(os.path.join(inc, "params.h")) as f:
        params = f.read()

    def block(text, macro):
        m = re.search(r"#define %s\(X\)(.*?)\n\s*\n" % macro, text, re.S)
        return m.group(1)

    outputs = re.findall(r"X\((\w+),\s*(\w+),\s*\"", block(engine, "FPEG_OUTPUT_LIST"))
    statuses = re.findall(r"X\(\w+,\s*(\d+),\s*\"(\w+)\"\)", block(engine, "FPEG_STATUS_LIST"))
    units = dict(re.findall(r"X\((\w+),\s*\"([^\"]*)\"\)", block(params, "FPEG_DIM_LIST")))
    assert len(outputs) >= 20 and len(statuses) >= 7 and "PRESSURE" in units
    return outputs, units, [name for num, name in sorted(statuses, key=lambda s: int(s[0]))]


def fixture_value(i, k):
    # tests/test_h5out.c fixture_value(): same IEEE operations in the same order.
    if (i * 7 + k) % 5 == 0:
        return float("nan")
    return ((i + 1) * 2.385 + (k + 1) * 0.173) * (1.0 + 0.01 * k)


def big_spec():
    return "model: otto\ncases:\n" + "  - {stroke: 31.2mm, compression_ratio: 9.5}  # case\n" * 1600


def fixtures():
    tmp = os.environ.get("FPEG_TEST_TMP") or "/tmp/fpeg_test_h5out_xarray"
    os.makedirs(tmp, exist_ok=True)
    tests_dir = os.path.dirname(os.path.abspath(tmp))
    exe = os.path.join(tests_dir, "test_h5out")
    if os.path.exists(exe):
        env = dict(os.environ, FPEG_TEST_TMP=tmp)
        p = subprocess.run([exe, tmp], env=env, capture_output=True, text=True, timeout=300)
        if p.returncode != 0:
            print(p.stdout, p.stderr)
            sys.exit("test_h5out failed (rc %d); cannot make fixtures" % p.returncode)
        where = tmp
    else:
        where = tests_dir
    grid = os.path.join(where, "h5out_fixture_grid.h5")
    cases = os.path.join(where, "h5out_fixture_cases.h5")
    if not (os.path.exists(grid) and os.path.exists(cases)):
        sys.exit("no fixtures: build tests/test_h5out (%s) first" % exe)
    return grid, cases


def open_strict(path, engine):
    """Opens and loads everything with every warning an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = xr.open_dataset(path, engine=engine)
        ds.load()
        return ds


def check_common(ds, tag, outputs, units, statuses, shape, dims, model):
    defined = [(k, n, d) for k, (n, d) in enumerate(outputs)
               if model == "realgas" or n not in ("T_max", "gamma_eff")]
    for k, name, dim in defined:
        if name in dims:
            continue
        check(name in ds.data_vars, "%s: output %s present" % (tag, name))
        if name not in ds.data_vars:
            continue
        v = ds[name]
        check(v.dims == dims, "%s: %s dims %s, expected %s" % (tag, name, v.dims, dims))
        check(v.dtype == np.float64, "%s: %s dtype %s" % (tag, name, v.dtype))
        check(v.attrs.get("units") == units[dim], "%s: %s units %r, expected %r"
              % (tag, name, v.attrs.get("units"), units[dim]))
        check(isinstance(v.attrs.get("long_name"), str) and v.attrs["long_name"],
              "%s: %s long_name" % (tag, name))
        n = int(np.prod(shape))
        want = np.array([fixture_value(i, k) for i in range(n)]).reshape(shape)
        check(np.array_equal(v.values, want, equal_nan=True),
              "%s: %s values equal the C fixture" % (tag, name))
    if model != "realgas":
        check("T_max" not in ds and "gamma_eff" not in ds,
              "%s: no realgas-only outputs for %s" % (tag, model))
    s = ds["status"]
    check(s.dims == dims, "%s: status dims %s" % (tag, s.dims))
    check(s.dtype == np.int8, "%s: status dtype %s" % (tag, s.dtype))
    n = int(np.prod(shape))
    check(np.array_equal(s.values, (np.arange(n) % len(statuses)).reshape(shape)),
          "%s: status values" % tag)
    fv = s.attrs.get("flag_values")
    check(fv is not None and np.asarray(fv).dtype == np.int8
          and list(np.asarray(fv)) == list(range(len(statuses))),
          "%s: flag_values %r" % (tag, fv))
    check(s.attrs.get("flag_meanings") == " ".join(statuses),
          "%s: flag_meanings %r" % (tag, s.attrs.get("flag_meanings")))
    check(s.attrs.get("long_name") == "case status", "%s: status long_name" % tag)
    a = ds.attrs
    check(a.get("Conventions") == "CF-1.8", "%s: Conventions %r" % (tag, a.get("Conventions")))
    check(a.get("model") == model, "%s: model %r" % (tag, a.get("model")))
    check(str(a.get("source", "")).startswith("fpeg "), "%s: source %r" % (tag, a.get("source")))
    check(a.get("threads") == 3, "%s: threads %r" % (tag, a.get("threads")))
    check(a.get("integrator_rtol") == 2.5e-9, "%s: integrator_rtol %r" % (tag, a.get("integrator_rtol")))
    check(a.get("integrator_steps_per_cycle") == 384, "%s: integrator_steps_per_cycle" % tag)
    check(a.get("start_time") == "2024-05-17T09:41:27Z", "%s: start_time" % tag)
    check(a.get("history") == "fpeg sweep test fixture", "%s: history" % tag)


def check_grid(path, outputs, units, statuses):
    dims = ("p_intake", "load", "bore")
    coords = {"p_intake": ([1.01325e5, 1.7e5], "Pa"),
              "load": ([285.5, 395.0, 512.25], "N s/m"),
              "bore": ([0.0412, 0.0525, 0.0607, 0.0731], "m")}
    for engine in ("h5netcdf", "netcdf4"):
        tag = "grid/" + engine
        ds = open_strict(path, engine)
        check(dict(ds.sizes) == {"p_intake": 2, "load": 3, "bore": 4},
              "%s: sizes %s" % (tag, dict(ds.sizes)))
        check(set(ds.coords) == set(dims), "%s: coords %s" % (tag, list(ds.coords)))
        for name, (vals, unit) in coords.items():
            c = ds[name]
            check(c.dims == (name,), "%s: %s is a dimension coordinate" % (tag, name))
            check(np.array_equal(c.values, vals), "%s: %s values %s" % (tag, name, c.values))
            check(c.attrs.get("units") == unit, "%s: %s units %r" % (tag, name, c.attrs.get("units")))
            check(bool(c.attrs.get("long_name")), "%s: %s long_name" % (tag, name))
        check_common(ds, tag, outputs, units, statuses, (2, 3, 4), dims, "realgas")
        check(ds.attrs.get("kind") == "grid", "%s: kind" % tag)
        check(ds.attrs.get("title") == "h5out fixture", "%s: title" % tag)
        check(ds.attrs.get("spec", "").startswith("model: realgas\nsweep:\n"), "%s: spec" % tag)
        # Label-based selection works: the grid is really labelled.
        v = ds["power"].sel(p_intake=1.7e5, load=395.0, bore=0.0607).item()
        i = (1 * 3 + 1) * 4 + 2
        want = fixture_value(i, [n for n, _ in outputs].index("power"))
        check(v == want or (np.isnan(v) and np.isnan(want)), "%s: sel power %r != %r" % (tag, v, want))
        if engine == "netcdf4":
            print(ds)
        ds.close()


def check_cases(path, outputs, units, statuses):
    for engine in ("h5netcdf", "netcdf4"):
        tag = "cases/" + engine
        ds = open_strict(path, engine)
        check(dict(ds.sizes) == {"case": 5}, "%s: sizes %s" % (tag, dict(ds.sizes)))
        c = ds["case"]
        check(c.dims == ("case",) and c.dtype == np.int64 and list(c.values) == list(range(5)),
              "%s: case coordinate %s %s" % (tag, c.dtype, c.values))
        check(c.attrs.get("units") == "1", "%s: case units" % tag)
        for name, vals, unit in (("stroke", [0.0312, 0.035, 0.0387, 0.0419, 0.0453], "m"),
                                 ("compression_ratio", [9.5, 11.25, 12.75, 14.125, 17.5], "1")):
            check(name in ds.data_vars and ds[name].dims == ("case",),
                  "%s: %s over case" % (tag, name))
            check(np.array_equal(ds[name].values, vals), "%s: %s values" % (tag, name))
            check(ds[name].attrs.get("units") == unit, "%s: %s units" % (tag, name))
        check_common(ds, tag, outputs, units, statuses, (5,), ("case",), "otto")
        check(ds.attrs.get("kind") == "cases", "%s: kind" % tag)
        check(ds.attrs.get("title") == "fpeg sweep", "%s: default title" % tag)
        check(ds.attrs.get("spec") == big_spec(), "%s: %d-byte spec read back whole" % (tag, len(big_spec())))
        if engine == "h5netcdf":
            print(ds)
        ds.close()


def check_ncdump(path, wants):
    p = subprocess.run(["ncdump", "-h", path], capture_output=True, text=True, timeout=60)
    check(p.returncode == 0, "ncdump -h %s: rc %d %s" % (path, p.returncode, p.stderr))
    check(p.stderr == "", "ncdump -h %s wrote to stderr: %r" % (path, p.stderr))
    for w in wants:
        check(w in p.stdout, "ncdump -h %s shows %r" % (os.path.basename(path), w))
    lines = [ln[:110] for ln in p.stdout.splitlines()]
    print("\n".join(lines[:14] + ["\t..."] + [ln for ln in lines if "status" in ln]))


def check_hdf5(path):
    """Plain HDF5 view: no netCDF-internal attributes, the filters asked for."""
    with h5py.File(path, "r") as f:
        internal = []

        def visit(name, obj):
            internal.extend("%s@%s" % (name, a) for a in obj.attrs if a.startswith("_Netcdf4"))

        f.visititems(visit)
        check(not internal, "no hand-written netCDF attributes: %s" % internal)
        d = f["f_n"]
        check(d.compression == "gzip" and d.compression_opts == 4 and d.shuffle,
              "f_n is shuffled and deflated at level 4")
        check(d.chunks is not None, "f_n is chunked")


def main():
    outputs, units, statuses = header_lists()
    grid, cases = fixtures()
    print("fixtures:", grid, cases)
    check_grid(grid, outputs, units, statuses)
    check_cases(cases, outputs, units, statuses)
    check_ncdump(grid, ["dimensions:\n\tp_intake = 2 ;\n\tload = 3 ;\n\tbore = 4 ;\n",
                        "\tdouble p_intake(p_intake) ;\n\t\tp_intake:units = \"Pa\" ;",
                        "\tdouble f_n(p_intake, load, bore) ;",
                        "\tbyte status(p_intake, load, bore) ;",
                        "status:flag_values = 0b, 1b, 2b, 3b, 4b, 5b, 6b ;",
                        "status:flag_meanings = \"%s\" ;" % " ".join(statuses),
                        ":Conventions = \"CF-1.8\" ;",
                        ":kind = \"grid\" ;"])
    check_ncdump(cases, ["dimensions:\n\tcase = 5 ;\n",
                         "\tint64 case(case) ;",
                         "\tdouble stroke(case) ;",
                         "\tdouble compression_ratio(case) ;\n\t\tcompression_ratio:units = \"1\" ;",
                         ":kind = \"cases\" ;"])
    check_hdf5(grid)
    check_hdf5(cases)
    if FAILS:
        print("test_h5out_xarray: %d failed" % len(FAILS))
        return 1
    print("test_h5out_xarray: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
