"""fpeg-plot map: the paper's Fig. 3, a filled contour map of any output
over any two sweep axes, with the cases that did not finish ok shaded.

build_map() returns the Matplotlib objects so tests (and notebooks) can
inspect labels and data without writing a file."""

import math
import warnings

import numpy as np
import matplotlib.colors as mcolors
from matplotlib.collections import PolyCollection
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator
from matplotlib.tri import Triangulation

from . import figure, files, units
from .errors import PlotError, not_found

DESCRIPTION = """\
Filled contour map of one output of an fpeg sweep over two of its axes (the
paper's Fig. 3), with labelled contour lines and the cases that did not finish
ok shaded by status.  Other axes are fixed with --select NAME=VALUE (nearest
grid value; VALUE may carry a unit: 5kg, 1.5bar, 30mm; a bare number is SI),
else at their first value.  A 1-D sweep gives a line plot; a case list
(kind "cases") a scatter / triangulated map over two varied parameters."""

EPILOG = """\
examples:
  fpeg-plot map fig3.h5
  fpeg-plot map fig3.h5 --var power --x p_intake --y stroke --select mass=5kg
  fpeg-plot map fig3.h5 --var efficiency -o eff.pdf"""


def add_parser(sub):
    p = sub.add_parser("map", help="contour map of an output over two sweep axes",
                       description=DESCRIPTION, epilog=EPILOG,
                       formatter_class=_raw())
    p.add_argument("file", help="sweep file (HDF5/netCDF-4) written by fpeg sweep")
    p.add_argument("--var", default="f_n",
                   help="output to map (default: f_n)")
    p.add_argument("--x", help="axis along x (default: the first axis)")
    p.add_argument("--y", help="axis along y (default: the next axis)")
    p.add_argument("--select", nargs="+", action="extend", default=[],
                   metavar="NAME=VALUE",
                   help="fix another axis at the grid value nearest VALUE")
    figure.add_output_options(p)
    p.set_defaults(run=run)
    return p


def _raw():
    import argparse
    return argparse.RawDescriptionHelpFormatter


def parse_selects(items):
    """['mass=5kg', ...] -> {'mass': '5kg'}."""
    out = {}
    for item in items or []:
        for part in [s for s in item.split(",") if s.strip()]:
            name, eq, value = part.partition("=")
            name, value = name.strip(), value.strip()
            if not eq or not name or not value:
                raise PlotError("--select '%s' is not NAME=VALUE (e.g. mass=5kg)" % part)
            if name in out:
                raise PlotError("--select %s given twice" % name)
            out[name] = value
    return out


# ---------------------------------------------------------------------------
# What to draw


class Slice:
    """The part of a file a map shows."""

    def __init__(self):
        self.kind = "grid"
        self.x = self.y = None
        self.xv = self.yv = None       # SI coordinates (grid) / values (cases)
        self.z = None                  # SI values, shape (ny, nx) / (nx,) / (n,)
        self.status = None             # int codes, same shape as z, or None
        self.fixed = []                # ["axis = value"] for the title
        self.others = []               # cases: varied parameters not shown
        self.notes = []                # lines for stdout


def _plan_grid(ds, path, var, x, y, select):
    da = ds[var]
    axes = [str(d) for d in da.dims]
    if not axes:
        raise PlotError("variable '%s' in %s is a single number; nothing to map"
                        % (var, path))
    for opt, name in (("--x", x), ("--y", y)):
        if name is not None and name not in axes:
            raise not_found(opt, name, "a dimension of %s" % path, "dimensions", axes)
    x = x or axes[0]
    if y is None:
        y = next((a for a in axes if a != x), None)
    if x == y:
        raise PlotError("--x and --y are both '%s'" % x)
    for name in select:
        if name not in axes:
            raise not_found("--select", name, "an axis of %s" % path, "axes", axes)
        if name in (x, y):
            raise PlotError("--select %s: '%s' is the map's %s axis; it cannot also "
                            "be fixed" % (name, name, "x" if name == x else "y"))
    s = Slice()
    index = {}
    for a in axes:
        if a in (x, y):
            continue
        coords = files.coord_values(ds, a)
        unit = files.units_of(ds, a)
        disp = units.display_for(unit, a, coords)
        if a in select:
            text = select[a]
            want = units.parse_value(text, unit, "--select %s=%s" % (a, text), a)
            i = int(np.nanargmin(np.abs(coords - want)))
            got = disp.fmt(coords[i])
            if math.isclose(coords[i], want, rel_tol=1e-9, abs_tol=1e-300):
                s.notes.append("%s = %s" % (a, got))
            else:
                s.notes.append("%s = %s (the grid value nearest %s)"
                               % (a, got, disp.fmt(want)))
        else:
            i = 0
            s.notes.append("%s fixed at %s (its first of %d values; choose with "
                           "--select %s=VALUE)" % (a, disp.fmt(coords[0]),
                                                  coords.size, a))
        index[a] = i
        s.fixed.append("%s = %s" % (a, disp.fmt(coords[i])))
    sub = da.isel(index)
    st = None
    if "status" in ds.variables:
        sda = ds["status"]
        sda = sda.isel({k: v for k, v in index.items() if k in sda.dims})
        if set(sda.dims) == set(sub.dims):
            st = sda
    # A map needs two axes with two values each; else it is a line.
    if y is not None and (ds.sizes[x] < 2 or ds.sizes[y] < 2):
        keep = x if ds.sizes[x] >= ds.sizes[y] else y
        drop = y if keep == x else x
        dcoords = files.coord_values(ds, drop)
        ddisp = units.display_for(files.units_of(ds, drop), drop, dcoords)
        s.fixed.append("%s = %s" % (drop, ddisp.fmt(dcoords[0])))
        s.notes.append("%s has a single value (%s): drawing a line over %s"
                       % (drop, ddisp.fmt(dcoords[0]), keep))
        sub = sub.isel({drop: 0})
        st = st.isel({drop: 0}) if st is not None else None
        x, y = keep, None
    s.x, s.y = x, y
    s.xv = files.coord_values(ds, x)
    if y is None:
        s.z = np.asarray(sub.transpose(x).values, dtype=float)
        s.status = files.status_codes(st.transpose(x)) if st is not None else None
    else:
        s.yv = files.coord_values(ds, y)
        s.z = np.asarray(sub.transpose(y, x).values, dtype=float)
        s.status = files.status_codes(st.transpose(y, x)) if st is not None else None
    return s


def _case_variables(ds):
    out = []
    for name, var in ds.variables.items():
        name = str(name)
        if name in ("case", "status") or var.dims != ("case",):
            continue
        if var.dtype.kind in "fiu":
            out.append(name)
    return out


def _plan_cases(ds, path, var, x, y, select):
    if "case" not in ds.dims:
        raise PlotError("%s says kind 'cases' but has no dimension 'case'" % path)
    if select:
        raise PlotError("--select fixes grid axes; %s is a case list (kind 'cases') "
                        "and has none" % path)
    if ds[var].dims != ("case",):
        raise PlotError("variable '%s' in %s is not over 'case'" % (var, path))
    candidates = _case_variables(ds)
    params = [c for c in candidates if c not in units.OUTPUTS]
    for opt, name in (("--x", x), ("--y", y)):
        if name is not None and name not in candidates:
            raise not_found(opt, name, "a variable over 'case' in %s" % path,
                            "varied parameters", params or candidates)
    x = x or (params[0] if params else None)
    if y is None and x is not None:
        y = next((p for p in params if p != x), None)
    if x is not None and x == y:
        raise PlotError("--x and --y are both '%s'" % x)
    s = Slice()
    s.kind = "cases"
    s.x, s.y = x, y
    n = ds.sizes["case"]
    s.xv = np.asarray(ds[x].values, dtype=float) if x else np.arange(n, dtype=float)
    s.yv = np.asarray(ds[y].values, dtype=float) if y else None
    s.z = np.asarray(ds[var].values, dtype=float)
    if "status" in ds.variables and ds["status"].dims == ("case",):
        s.status = files.status_codes(ds["status"])
    s.notes.append("%d cases" % n)
    s.others = [p for p in params if p not in (x, y)]
    if s.others and y is not None:
        s.notes.append("other varied parameters (%s) differ from point to point: "
                       "scatter only, no contours" % ", ".join(s.others))
    return s


# ---------------------------------------------------------------------------
# Drawing


def _edges(c):
    c = np.asarray(c, dtype=float)
    if c.size == 1:
        half = abs(c[0]) * 0.05 or 0.5
        return np.array([c[0] - half, c[0] + half])
    mid = 0.5 * (c[:-1] + c[1:])
    return np.concatenate(([c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]))


def _levels(lo, hi):
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return None
    if hi <= lo:
        d = max(abs(lo) * 1e-6, 1e-12)
        return np.array([lo - d, hi + d])
    return MaxNLocator(nbins=12).tick_values(lo, hi)


def _label_format(levels):
    step = float(np.min(np.diff(levels))) if len(levels) > 1 else 1.0
    for d in range(0, 8):
        scaled = step * 10 ** d
        if abs(scaled - round(scaled)) < 1e-6 * max(1.0, scaled):
            return "%%.%df" % d
    return "%.3g"


def _status_legend(codes, table, noun, include_ok=False):
    """[(code, name, count)] for every status that occurs (ok only when
    include_ok)."""
    out = []
    if codes is None:
        return out
    for code in sorted(set(int(c) for c in np.unique(codes))):
        if code == 0 and not include_ok:
            continue
        n = int(np.count_nonzero(codes == code))
        name = files.status_name(table, code) if code >= 0 else "no status"
        out.append((code, name, n))
    return out


def _patch(name, n, noun):
    color, hatch = figure.status_style(name)
    import matplotlib.colors as mcolors
    rgba = mcolors.to_rgba(color, 0.35)
    plural = noun if n == 1 else noun + "s"
    return Patch(facecolor=rgba, edgecolor=color, hatch=hatch,
                 label="%s (%d %s)" % (name, n, plural))


def _shade_cells(ax, codes, xe, ye, table):
    import matplotlib.colors as mcolors
    handles = []
    for code, name, n in _status_legend(codes, table, "cell"):
        color, hatch = figure.status_style(name)
        jj, ii = np.nonzero(codes == code)
        verts = [[(xe[i], ye[j]), (xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1]),
                  (xe[i], ye[j + 1])] for j, i in zip(jj, ii)]
        coll = PolyCollection(verts, facecolors=[mcolors.to_rgba(color, 0.35)],
                              edgecolors=[color], linewidths=0.0, hatch=hatch,
                              zorder=3)
        ax.add_collection(coll)
        handles.append(_patch(name, n, "cell"))
    return handles


def _shade_intervals(ax, codes, xe, table):
    import matplotlib.colors as mcolors
    handles = []
    for code, name, n in _status_legend(codes, table, "case"):
        color, hatch = figure.status_style(name)
        idx = np.nonzero(codes == code)[0]
        verts = [[(xe[i], 0), (xe[i + 1], 0), (xe[i + 1], 1), (xe[i], 1)] for i in idx]
        coll = PolyCollection(verts, facecolors=[mcolors.to_rgba(color, 0.3)],
                              edgecolors=[color], linewidths=0.0, hatch=hatch,
                              transform=ax.get_xaxis_transform(), zorder=1)
        ax.add_collection(coll)
        handles.append(_patch(name, n, "case"))
    return handles


def _no_data(ax, var):
    ax.text(0.5, 0.5, "no finite values of %s here" % var, transform=ax.transAxes,
            ha="center", va="center", fontsize=12, color="0.3")


def _fixed_parameters(ds, shown):
    """'name = value' for each parameter the spec fixed (its `parameters:`
    section), in display units, leaving out those the map shows."""
    out = []
    for name, si, text in files.spec_parameters(ds):
        if name in shown:
            continue
        if si is None:
            out.append("%s = %s" % (name, text))
        else:
            disp = units.display_for(units.known_unit(name), name, [si])
            out.append("%s = %s" % (name, disp.fmt(si)))
    return out


def _title(ax, long_name, var, model, fixed, spec_fixed, others=()):
    """Line 1: what is mapped and where it comes from (a closed form, or the
    model that simulated it); then the fixed parameters: the slice of the
    other axes and every parameter the spec set, wrapped."""
    if var in units.CLOSED_FORM:
        source = "closed form (MODEL.md)"
    elif var == "status":
        source = "model %s" % model if model else ""
    else:
        source = "simulated, model %s" % model if model else ""
    first = "%s (%s)%s" % (long_name, var, ": " + source if source else "")
    items = list(fixed) + list(spec_fixed)
    if others:
        items.append("also varied: " + " ".join(others))
    if not items:
        items = ["all other parameters at the prototype (MODEL.md defaults)"]
    ax.set_title(first + "\n" + figure.wrap_items(items, 95), fontsize=10)


def _cell_fill(ax, cf, xe, ye, Zm):
    """Each cell in the colour of its contour band, under the contour fill:
    contourf stops at the outermost cell centres, so without this a half cell
    stays white along the plot's edges and beside every masked (failed) cell,
    a staircase at the collision boundary."""
    colors = cf.to_rgba(np.asarray(cf.layers))
    cmap = mcolors.ListedColormap(colors)
    norm = mcolors.BoundaryNorm(np.asarray(cf.levels), len(colors))
    return ax.pcolormesh(xe, ye, Zm, cmap=cmap, norm=norm, shading="flat",
                         edgecolors="none", antialiased=False, zorder=0.9)


def _draw_grid2d(fig, ax, s, var, vdisp, vlabel, xdisp, ydisp, table):
    X, Y = xdisp(s.xv), ydisp(s.yv)
    xe, ye = _edges(X), _edges(Y)
    Z = vdisp(s.z)
    finite = np.isfinite(Z)
    cbar = None
    if finite.any():
        levels = _levels(float(np.min(Z[finite])), float(np.max(Z[finite])))
        Zm = np.ma.masked_invalid(Z)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cf = ax.contourf(X, Y, Zm, levels=levels, cmap="viridis", zorder=1)
            _cell_fill(ax, cf, xe, ye, Zm)
            cbar = fig.colorbar(cf, ax=ax, pad=0.02)
            if len(levels) > 2 and np.count_nonzero(finite) >= 4:
                lines = levels if len(levels) <= 8 else levels[::2]
                cs = ax.contour(X, Y, Zm, levels=lines, colors="k",
                                linewidths=0.6, zorder=2)
                if cs.allsegs and any(len(seg) for seg in cs.allsegs):
                    ax.clabel(cs, inline=True, fontsize=8, fmt=_label_format(levels))
                    cbar.add_lines(cs)
        cbar.set_label(vlabel)
    else:
        _no_data(ax, var)
    if s.xv.size * s.yv.size <= 900:
        gx, gy = np.meshgrid(X, Y)
        ax.plot(gx.ravel(), gy.ravel(), linestyle="none", marker=".", ms=2.5,
                color="k", alpha=0.4, zorder=2)
    handles = []
    if s.status is not None:
        handles = _shade_cells(ax, s.status, xe, ye, table)
    _cell_limits(ax, xe, ye)
    return cbar, handles


def _cell_limits(ax, xe, ye):
    """Axes limits at the outer cell edges, so edge cells show whole."""
    ax.set_xlim(float(np.min(xe)), float(np.max(xe)))
    ax.set_ylim(float(np.min(ye)), float(np.max(ye)))


OK_COLOR = "#b7dfa5"  # a pale green: ok cells of a status map


def _status_color(name):
    return OK_COLOR if name == "ok" else figure.status_style(name)[0]


def _draw_status(fig, ax, s, xdisp, ydisp, table):
    """A categorical map of the case status: one colour per status present,
    named in the legend with its count (the status is a code, so no
    contours and no colour bar)."""
    noun = "cell" if s.kind == "grid" and s.y is not None else "case"
    present = _status_legend(s.status, table, noun, include_ok=True)
    handles = []
    cells = s.kind == "grid" and s.y is not None  # hatched like the other maps
    for code, name, n in present:
        color, hatch = figure.status_style(name)
        handles.append(Patch(facecolor=_status_color(name),
                             edgecolor="0.3" if name == "ok" else "0.15",
                             hatch=hatch if cells and name != "ok" else None,
                             label="%s (%d %s%s)" % (name, n, noun,
                                                     "" if n == 1 else "s")))
    X = xdisp(s.xv)
    if s.kind == "grid" and s.y is not None:
        Y = ydisp(s.yv)
        xe, ye = _edges(X), _edges(Y)
        codes = [c for c, _, _ in present]
        index = np.full(s.status.shape, -1)
        for k, c in enumerate(codes):
            index[s.status == c] = k
        cmap = mcolors.ListedColormap([_status_color(nm) for _, nm, _ in present])
        norm = mcolors.BoundaryNorm(np.arange(len(codes) + 1) - 0.5, len(codes))
        ax.pcolormesh(xe, ye, np.ma.masked_less(index, 0), cmap=cmap, norm=norm,
                      shading="flat", edgecolors="none", antialiased=False,
                      zorder=1)
        for code, name, n in present:  # hatch the failures as the other maps do
            if code == 0:
                continue
            color, hatch = figure.status_style(name)
            jj, ii = np.nonzero(s.status == code)
            verts = [[(xe[i], ye[j]), (xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1]),
                      (xe[i], ye[j + 1])] for j, i in zip(jj, ii)]
            ax.add_collection(PolyCollection(verts, facecolors=[(0, 0, 0, 0)],
                                             edgecolors=["0.15"], linewidths=0.0,
                                             hatch=hatch, zorder=2))
        _cell_limits(ax, xe, ye)
    elif s.y is None:  # 1-D: bands along x
        xe = _edges(X) if s.kind == "grid" else None
        for code, name, n in present:
            m = s.status == code
            if xe is not None:
                verts = [[(xe[i], 0), (xe[i + 1], 0), (xe[i + 1], 1), (xe[i], 1)]
                         for i in np.nonzero(m)[0]]
                ax.add_collection(PolyCollection(
                    verts, facecolors=[_status_color(name)], edgecolors="none",
                    transform=ax.get_xaxis_transform(), zorder=1))
            else:
                ax.scatter(X[m], np.full(np.count_nonzero(m), 0.5), marker="|",
                           s=200, color=_status_color(name),
                           transform=ax.get_xaxis_transform(), zorder=3)
        if xe is not None:
            ax.set_xlim(float(np.min(xe)), float(np.max(xe)))
        ax.set_yticks([])
    else:  # a case list: points coloured by status
        Y = ydisp(s.yv)
        for code, name, n in present:
            m = s.status == code
            ax.scatter(X[m], Y[m], marker="o" if name == "ok"
                       else figure.STATUS_MARKER.get(name, "o"), s=28,
                       color=_status_color(name), edgecolors="k", linewidths=0.3,
                       zorder=3)
    return handles


def _draw_line(ax, s, var, vdisp, vlabel, xdisp, table):
    X = xdisp(s.xv)
    Z = vdisp(s.z)
    order = np.argsort(X)
    ok = np.ones(X.shape, bool) if s.status is None else (s.status == 0)
    finite = np.isfinite(Z)
    if finite.any():
        ax.plot(X[order], np.where(ok & finite, Z, np.nan)[order], "-o", ms=3,
                lw=1.4, color="C0", zorder=3,
                label=var if s.status is None else "%s (ok)" % var)
        other = finite & ~ok
        if other.any():
            ax.plot(X[other], Z[other], "o", mfc="none", color="C3", ms=5,
                    label="%s (not ok)" % var, zorder=3)
    else:
        _no_data(ax, var)
    handles = []
    if s.status is not None:
        if s.kind == "grid":
            xe = _edges(X)
            handles = _shade_intervals(ax, s.status, xe, table)
            ax.set_xlim(float(np.min(xe)), float(np.max(xe)))
        else:
            handles = _status_markers(ax, s, X, None, table, "case")
    ax.set_ylabel(vlabel)
    return handles


def _status_markers(ax, s, X, Y, table, noun):
    handles = []
    for code, name, n in _status_legend(s.status, table, noun):
        color, _ = figure.status_style(name)
        m = s.status == code
        if Y is None:  # a rug along the bottom
            h = ax.scatter(X[m], np.full(np.count_nonzero(m), 0.03), marker="|",
                           s=80, color=color, transform=ax.get_xaxis_transform(),
                           zorder=4)
        else:
            h = ax.scatter(X[m], Y[m], marker=figure.STATUS_MARKER.get(name, "o"),
                           s=28, color=color, edgecolors="k", linewidths=0.3,
                           zorder=4)
        h.set_label("%s (%d %s%s)" % (name, n, noun, "" if n == 1 else "s"))
        handles.append(h)
    return handles


def _draw_cases2d(fig, ax, s, var, vdisp, vlabel, xdisp, ydisp, table):
    X, Y, Z = xdisp(s.xv), ydisp(s.yv), vdisp(s.z)
    ok = np.ones(X.shape, bool) if s.status is None else (s.status == 0)
    good = ok & np.isfinite(X) & np.isfinite(Y) & np.isfinite(Z)
    cbar = None
    if good.any():
        levels = _levels(float(np.min(Z[good])), float(np.max(Z[good])))
        mappable = None
        # Contours only when x and y are all that varies: a projection of a
        # higher-dimensional design would interpolate between unlike cases.
        if np.count_nonzero(good) >= 10 and len(levels) > 2 and not s.others:
            try:
                xs, ys = X[good], Y[good]
                xn = (xs - xs.min()) / (np.ptp(xs) or 1.0)
                yn = (ys - ys.min()) / (np.ptp(ys) or 1.0)
                tri = Triangulation(xs, ys, Triangulation(xn, yn).triangles)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    mappable = ax.tricontourf(tri, Z[good], levels=levels,
                                              cmap="viridis", alpha=0.9, zorder=1)
                    cs = ax.tricontour(tri, Z[good], levels=levels[::2], colors="k",
                                       linewidths=0.5, zorder=2)
                    ax.clabel(cs, inline=True, fontsize=8, fmt=_label_format(levels))
            except (RuntimeError, ValueError):
                mappable = None  # collinear or degenerate points: scatter only
        sc = ax.scatter(X[good], Y[good], c=Z[good], cmap="viridis",
                        vmin=levels[0], vmax=levels[-1], s=22, edgecolors="k",
                        linewidths=0.3, zorder=3)
        cbar = fig.colorbar(mappable if mappable is not None else sc, ax=ax, pad=0.02)
        cbar.set_label(vlabel)
    else:
        _no_data(ax, var)
    handles = []
    if s.status is not None:
        handles = _status_markers(ax, s, X, Y, table, "case")
    return cbar, handles


def _axes(ds, s):
    """Names the sweep varies (grid axes or varied parameters): never listed
    as fixed."""
    if s.kind == "cases":
        return [p for p in _case_variables(ds) if p not in units.OUTPUTS]
    return [str(d) for d in ds.dims]


def build_map(source, var="f_n", x=None, y=None, select=None, report=None):
    """Builds the map of `var` from a file path (or an open xarray Dataset).
    Returns (fig, ax, cbar); cbar is None for line plots and maps without
    finite values.  Lines worth telling the user are appended to `report`."""
    if isinstance(source, str):
        path = source
        ds = files.open_dataset(path)
    else:
        ds, path = source, getattr(source, "encoding", {}).get("source", "the dataset")
    select = select or {}
    kind = files.kind_of(ds)
    if kind == "optimize":
        raise PlotError("%s is an optimizer file; plot it with 'fpeg-plot opt'" % path)
    files.check_variable(ds, var, path)
    if kind == "cases":
        s = _plan_cases(ds, path, var, x, y, select)
    else:
        s = _plan_grid(ds, path, var, x, y, select)
    table = files.status_table(ds)
    model = files.attr_str(ds, "model")

    vunit = files.units_of(ds, var)
    vdisp = units.display_for(vunit, var, s.z)
    vlabel = units.label(files.long_name_of(ds, var), vdisp)
    fig, ax = figure.new_figure()
    if s.x is not None:
        xunit = files.units_of(ds, s.x)
        xdisp = units.display_for(xunit, s.x, s.xv)
        ax.set_xlabel(units.label(files.long_name_of(ds, s.x), xdisp))
    else:
        xdisp = units.Display("-")
        ax.set_xlabel("case")
    ydisp = None
    if s.y is not None:
        yunit = files.units_of(ds, s.y)
        ydisp = units.display_for(yunit, s.y, s.yv)
        ax.set_ylabel(units.label(files.long_name_of(ds, s.y), ydisp))

    cbar = None
    if var == "status":
        if s.status is None:
            s.status = files.status_codes_array(s.z)
        handles = _draw_status(fig, ax, s, xdisp, ydisp, table)
    elif s.y is None:
        handles = _draw_line(ax, s, var, vdisp, vlabel, xdisp, table)
        ax.set_ylabel(vlabel)
    elif s.kind == "cases":
        cbar, handles = _draw_cases2d(fig, ax, s, var, vdisp, vlabel, xdisp, ydisp,
                                      table)
    else:
        cbar, handles = _draw_grid2d(fig, ax, s, var, vdisp, vlabel, xdisp, ydisp,
                                     table)
    _title(ax, files.long_name_of(ds, var), var, model, s.fixed,
           _fixed_parameters(ds, [a for a in (s.x, s.y) if a] + _axes(ds, s)),
           s.others)
    if var == "status":
        if handles:
            ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                      borderaxespad=0.0, fontsize=8, framealpha=0.95,
                      title="case status", title_fontsize=8)
        handles = []
    elif s.y is None:
        line_handles, _ = ax.get_legend_handles_labels()
        handles = line_handles + handles
    if handles:
        ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.9)
    if report is not None:
        report.extend(s.notes)
        if not np.isfinite(s.z).any():
            report.append("%s has no finite values here%s" % (
                var, " (the linear model defines no pressure)"
                if model == "linear" and var in ("p_max", "T_max", "gamma_eff") else ""))
        noun = "cell" if s.kind == "grid" and s.y is not None else "case"
        for code, name, n in _status_legend(s.status, table, noun,
                                            include_ok=var == "status"):
            report.append("%s: %d %s%s" % (name, n, noun, "" if n == 1 else "s"))
    return fig, ax, cbar


def run(args):
    select = parse_selects(args.select)
    files.check_input(args.file)
    out, fmt = figure.output_path(args, [args.file],
                                  figure.default_base(args.file, "map", args.var))
    report = []
    fig, _, _ = build_map(args.file, var=args.var, x=args.x, y=args.y,
                          select=select, report=report)
    for line in report:
        print("map: %s" % line)
    figure.save(fig, out, fmt)
    return 0
