"""fpeg-plot summary: a text table of what a file holds: kind, model, axes
with ranges in display units, case count, counts by status, where the
maximum power is; for optimizer files the best design."""

import argparse

import numpy as np

from . import files, units
from .errors import PlotError

DESCRIPTION = """\
Prints what an fpeg file holds: kind, model, axes (or varied parameters) with
their ranges and units, the number of cases, counts by status, and where the
maximum power of the cases that finished ok lies; for optimizer files the
objective, the evaluations and the best design."""

EPILOG = """\
examples:
  fpeg-plot summary fig3.h5
  fpeg-plot summary opt.h5"""

_SKIP_ATTRS = {"spec", "Conventions", "kind", "model", "title", "source",
               "objective", "sense", "variables"}


def add_parser(sub):
    p = sub.add_parser("summary", help="text summary of a sweep or optimizer file",
                       description=DESCRIPTION, epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", help="fpeg HDF5 file (sweep, case list or optimizer)")
    p.set_defaults(run=run)
    return p


def _row(key, value):
    return "%-12s %s" % (key + ":", value)


def _range(values, disp):
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return "no finite values"
    lo, hi = disp.scalar(v.min()), disp.scalar(v.max())
    unit = "" if disp.unit == "-" else " " + disp.unit
    if lo == hi:
        return "%.6g%s" % (lo, unit)
    return "%.6g .. %.6g%s" % (lo, hi, unit)


def status_lines(codes, table):
    lines = []
    codes = np.asarray(codes).ravel()
    width = max(len(n) for n in table.values())
    for code in sorted(table):
        lines.append("  %-*s %8d" % (width, table[code], int(np.count_nonzero(codes == code))))
    for code in sorted(set(np.unique(codes).tolist()) - set(table)):
        name = "unknown(%d)" % code if code >= 0 else "no status"
        lines.append("  %-*s %8d" % (width, name, int(np.count_nonzero(codes == code))))
    return lines


def _attr_lines(attrs):
    rows = []
    for k, v in attrs.items():
        k = str(k)
        if k in _SKIP_ATTRS or k.startswith("_"):
            continue
        text = " ".join(str(files.attr_value(v)).split())
        if k == "spec_sha256":
            text = text[:16]
        if len(text) > 64:
            text = text[:61] + "..."
        rows.append((k, text))
    width = max((len(k) for k, _ in rows), default=0)
    return ["  %-*s  %s" % (width, k, text) for k, text in rows]


def _header(path, kind, attrs):
    out = [_row("file", path), _row("kind", kind)]
    for key in ("model", "title", "source"):
        v = files.attr_str(attrs, key)
        if v:
            out.append(_row(key, " ".join(v.split())))
    return out


def _max_power(ds, codes):
    """(index tuple, value) of the largest finite power among ok cases."""
    if "power" not in ds.variables:
        return None, "no 'power' variable"
    p = np.asarray(ds["power"].values, dtype=float)
    good = np.isfinite(p)
    if codes is not None and codes.shape == p.shape:
        good &= codes == 0
    if not good.any():
        return None, "none (no case finished ok with a finite power)"
    flat = np.where(good, p, -np.inf).argmax()
    return np.unravel_index(flat, p.shape), p.ravel()[flat]


def summarise_grid(ds, path, kind):
    out = _header(path, kind, ds.attrs)
    ref = "status" if "status" in ds.variables else next(
        (v for v in files.data_variables(ds) if ds[v].ndim), None)
    if ref is None:
        raise PlotError("%s holds no data variables" % path)
    axes = [str(d) for d in ds[ref].dims]
    codes = files.status_codes(ds["status"]) if "status" in ds.variables else None
    if kind == "cases":
        params = [str(n) for n, v in ds.variables.items()
                  if v.dims == ("case",) and n not in ("case", "status")
                  and str(n) not in units.OUTPUTS and v.dtype.kind in "fiu"]
        out.append(_row("parameters", "%d varied" % len(params)))
        names = params
    else:
        out.append(_row("axes", "%d (spec order)" % len(axes)))
        names = axes
    width = max([len(n) for n in names] + [4])
    lwidth = max([len(files.long_name_of(ds, n)) for n in names] + [4])
    for name in names:
        vals = files.coord_values(ds, name) if name in ds.dims else \
            np.asarray(ds[name].values, dtype=float)
        disp = units.display_for(files.units_of(ds, name), name, vals)
        count = "%d values" % vals.size if kind != "cases" else \
            "%d distinct" % np.unique(vals[np.isfinite(vals)]).size
        out.append("  %-*s  %-*s  %-28s %s" % (width, name, lwidth,
                                              files.long_name_of(ds, name),
                                              _range(vals, disp), count))
    n = int(np.prod([ds.sizes[a] for a in axes])) if axes else 0
    out.append(_row("cases", "%d" % n))
    if codes is not None:
        out.append("status:")
        out.extend(status_lines(codes, files.status_table(ds)))
    where, value = _max_power(ds, codes)
    if where is None:
        out.append(_row("max power", value))
    else:
        disp = units.display_for(files.units_of(ds, "power") or "W", "power", [value])
        pdims = ds["power"].dims
        coords = []
        if kind == "cases":
            i = int(where[0])
            for name in names:
                v = float(ds[name].values[i])
                coords.append("%s = %s" % (name, units.display_for(
                    files.units_of(ds, name), name, [v]).fmt(v, 6)))
            at = "case %d (%s)" % (i, ", ".join(coords))
        else:
            for dim, i in zip(pdims, where):
                c = files.coord_values(ds, dim)
                d = units.display_for(files.units_of(ds, dim), dim, c)
                coords.append("%s = %s" % (dim, d.fmt(c[int(i)], 6)))
            at = ", ".join(coords)
        out.append(_row("max power", "%s at %s (over cases that finished ok)"
                        % (disp.fmt(value, 6), at)))
    extra = _attr_lines(ds.attrs)
    if extra:
        out.append("attributes:")
        out.extend(extra)
    return out


def _starts(opt):
    """'9 (and a 1000-point global sample)': the local searches, as `fpeg
    optimize` counts them.  Files that record starts_requested carry that
    count in `starts`; older ones hold the spec's value there, so the count
    is that of the distinct start ids (the sample's -1 is not a start)."""
    ids = np.asarray(opt.evals["start"]).astype(int) if "start" in opt.evals else None
    if "starts_requested" in opt.attrs and "starts" in opt.attrs:
        n = int(opt.attrs["starts"])
    elif ids is not None:
        n = len(set(ids[ids >= 0].tolist()))
    else:
        return None
    sample = int(np.count_nonzero(ids < 0)) if ids is not None else 0
    if sample:
        return "%d (after a %d-point global sample)" % (n, sample)
    return "%d" % n


def summarise_opt(path):
    from . import opt as optmod

    opt = optmod.load(path)
    out = _header(path, "optimize", opt.attrs)
    out.append(_row("objective", "%s %s" % (opt.sense, opt.objective_name)))
    if opt.variables:
        out.append(_row("variables", " ".join(opt.variables)))
    n = opt.count
    out.append(_row("evaluations", "%d" % n))
    if n:
        starts = _starts(opt)
        if starts is not None:
            out.append(_row("starts", starts))
        feas = optmod.feasible_mask(opt, n)
        out.append(_row("feasible", "%d" % int(np.count_nonzero(feas))))
        obj = optmod.objective_values(opt)
        if obj is not None:
            out.append(_row("failed", "%d (no objective value)"
                            % int(np.count_nonzero(~np.isfinite(obj)))))
        if "status" in opt.evals:
            out.append("status:")
            out.extend(status_lines(np.asarray(opt.evals["status"]).astype(int),
                                    dict(enumerate(files.STATUS_NAMES))))
        for v in opt.variables:
            if v in opt.evals:
                disp = units.display_for(opt.unit(v), v, opt.evals[v])
                out.append("  %-16s searched %s" % (v, _range(opt.evals[v], disp)))
    design, source = optmod.best_design(opt)
    if design:
        out.append("best design (%s):" % source)
        out.extend("  " + line for line in optmod.design_lines(opt, design))
    else:
        out.append(_row("best", "no feasible design"))
    if opt.best_refined:
        out.append("best design re-run at 4x steps (best_refined):")
        out.extend("  " + line for line in optmod.design_lines(opt, opt.best_refined))
    extra = _attr_lines(opt.attrs)
    if extra:
        out.append("attributes:")
        out.extend(extra)
    return out


def summarise(path):
    """The summary as a list of lines."""
    files.check_input(path)
    try:
        import h5py
        with h5py.File(path, "r") as f:
            kind = files.attr_str(f, "kind")
            is_opt = (kind or "").lower() == "optimize" or \
                (kind is None and isinstance(f.get("eval"), h5py.Group))
    except OSError as exc:
        raise PlotError("cannot read '%s' as an fpeg HDF5 file (%s)"
                        % (path, " ".join(str(exc).split())))
    if is_opt:
        return summarise_opt(path)
    ds = files.open_dataset(path)
    kind = files.kind_of(ds)
    if kind == "optimize":
        return summarise_opt(path)
    return summarise_grid(ds, path, kind)


def run(args):
    for line in summarise(args.file):
        print(line)
    return 0
