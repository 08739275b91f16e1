"""fpeg-plot opt: an optimizer run's history.  Every evaluation's objective
coloured by start, infeasible ones marked apart, the best feasible value so
far as a line, and the best design in a text box (and on stdout)."""

import argparse
import math

import numpy as np
from matplotlib.lines import Line2D

from . import figure, files, units
from .errors import PlotError

DESCRIPTION = """\
History of an fpeg optimizer run: the objective of every evaluation in order,
coloured by start; infeasible evaluations as crosses, failed ones (no
objective) as ticks along the bottom; the best feasible value so far as a
step line; the best design in a text box.  The best design is also printed."""

EPILOG = """\
examples:
  fpeg-plot opt opt.h5
  fpeg-plot opt opt.h5 -o history.svg"""


def add_parser(sub):
    p = sub.add_parser("opt", help="optimizer history and best design",
                       description=DESCRIPTION, epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", help="optimizer file (HDF5) written by fpeg optimize")
    figure.add_output_options(p)
    p.set_defaults(run=run)
    return p


def load(path):
    opt = files.read_opt(path)
    kind = str(opt.attrs.get("kind", "optimize")).lower()
    if kind != "optimize" and not opt.best and "objective" not in opt.evals:
        raise PlotError("%s is not an optimizer file (kind '%s'); try 'fpeg-plot "
                        "map' or 'summary'" % (path, kind))
    if not opt.evals and not opt.best:
        raise PlotError("%s holds no evaluations ('eval') and no best design" % path)
    return opt


def objective_values(opt):
    if "objective" in opt.evals:
        return np.asarray(opt.evals["objective"], dtype=float)
    name = opt.objective_name
    if name in opt.evals:
        return np.asarray(opt.evals[name], dtype=float)
    return None


def objective_unit(opt):
    u = opt.eval_attrs.get("objective", {}).get("units")
    if u is not None:
        return units.normalise_unit(u)
    return opt.unit(opt.objective_name)


def feasible_mask(opt, n):
    if "feasible" in opt.evals:
        return np.asarray(opt.evals["feasible"]).astype(int) != 0
    if "status" in opt.evals:
        return np.asarray(opt.evals["status"]).astype(int) == 0
    return np.ones(n, bool)


def best_so_far(obj, feasible, sense):
    """Running best of the feasible, finite objective values (NaN before the
    first one)."""
    out = np.full(obj.shape, np.nan)
    best = math.nan
    for i, (v, ok) in enumerate(zip(obj, feasible)):
        if ok and math.isfinite(v):
            if not math.isfinite(best) or (v > best if sense == "maximize" else v < best):
                best = v
        out[i] = best
    return out


def best_design(opt):
    """The best design: the file's `best` group, else the best feasible
    evaluation.  Returns ({name: SI value}, where it came from)."""
    if opt.best:
        return opt.best, "best"
    obj = objective_values(opt)
    if obj is None or obj.size == 0:
        return {}, None
    ok = feasible_mask(opt, obj.size) & np.isfinite(obj)
    if not ok.any():
        return {}, None
    idx = np.nonzero(ok)[0]
    pick = idx[np.argmax(obj[idx]) if opt.sense == "maximize" else np.argmin(obj[idx])]
    design = {}
    for name in opt.variables + [k for k in opt.evals if k.startswith("constraint_")]:
        if name in opt.evals:
            design[name] = float(opt.evals[name][pick])
    design[opt.objective_name] = float(obj[pick])
    return design, "evaluation %d" % int(pick)


def _ordered(opt, design):
    first = [v for v in opt.variables if v in design]
    if opt.objective_name in design and opt.objective_name not in first:
        first.append(opt.objective_name)
    return first + [k for k in design if k not in first]


def design_lines(opt, design):
    lines = []
    names = _ordered(opt, design)
    width = max((len(n) for n in names), default=0)
    for name in names:
        unit = opt.unit(name)
        disp = units.display_for(unit, name, [design[name]])
        lines.append("%-*s = %s" % (width, name, disp.fmt(design[name], 5)))
    return lines


def _box_lines(opt, design):
    """The best design for the panel beside the plot: the variables, the
    objective and the constrained outputs (everything else is on stdout)."""
    keep = [v for v in opt.variables if v in design]
    if opt.objective_name in design and opt.objective_name not in keep:
        keep.append(opt.objective_name)
    for k in opt.evals:
        name = k[len("constraint_"):] if k.startswith("constraint_") else None
        if name and name in design and name not in keep:
            keep.append(name)
    if not keep:
        keep = list(design)
    return design_lines(opt, {k: design[k] for k in keep})


def _segments(starts):
    """[(start id, first row, end row)] of runs of equal start ids."""
    out, i, n = [], 0, len(starts)
    while i < n:
        j = i
        while j < n and starts[j] == starts[i]:
            j += 1
        out.append((int(starts[i]), i, j))
        i = j
    return out


def build_opt(path):
    """(fig, ax, opt) of the history; prints nothing.

    x is the evaluation's row in the file: the global sample first (start
    -1, grey, on a shaded band), then each local start in its own band and
    colour, labelled at the top.  One step line is the best feasible value
    so far over the whole run.  Failed evaluations (no objective) are ticks
    along the bottom, outside the y range of the data.  The legend and the
    best design sit in a panel to the right of the plot."""
    opt = load(path)
    obj = objective_values(opt)
    fig = figure.Figure(figsize=(figure.WIDTH_IN, figure.HEIGHT_IN), dpi=figure.DPI)
    grid = fig.add_gridspec(1, 2, width_ratios=(2.7, 1.0), wspace=0.03,
                            left=0.075, right=0.995, bottom=0.085, top=0.9)
    fig.fpeg_layout_done = True
    ax = fig.add_subplot(grid[0, 0])
    side = fig.add_subplot(grid[0, 1])
    side.axis("off")
    ax.grid(True, linestyle=":", linewidth=0.6, alpha=0.6)
    ax.set_axisbelow(True)
    oname = opt.objective_name
    ounit = objective_unit(opt)
    long_name = opt.long_name(oname) if oname != "objective" else "objective"
    handles = []
    if obj is not None and obj.size:
        n = obj.size
        order = np.arange(n, dtype=float)
        disp = units.display_for(ounit, oname, obj)
        y = disp(obj)
        feas = feasible_mask(opt, n)
        starts = (np.asarray(opt.evals["start"]).astype(int)
                  if "start" in opt.evals and len(opt.evals["start"]) == n
                  else np.zeros(n, int))
        local_ids = sorted(set(starts.tolist()) - {-1})
        cmap = figure_cmap(len(local_ids))
        color_of = {sid: cmap(k) for k, sid in enumerate(local_ids)}
        color_of[-1] = (0.45, 0.45, 0.45, 1.0)
        for sid, i0, i1 in _segments(starts):
            if sid == -1:
                ax.axvspan(i0 - 0.5, i1 - 0.5, color="0.92", zorder=0, lw=0)
            elif i0 > 0:
                ax.axvline(i0 - 0.5, color="0.75", lw=0.6, zorder=0)
        for sid, i0, i1 in _segments(starts):
            label = "Sobol sample" if sid == -1 else "start %d" % sid
            if (i1 - i0) >= 0.035 * n:  # room for a label over its band
                ax.text(0.5 * (i0 + i1 - 1), 1.01, label if sid == -1 else str(sid),
                        transform=ax.get_xaxis_transform(), ha="center",
                        va="bottom", fontsize=7, color=color_of[sid])
        first_local = True
        for sid in sorted(color_of):
            m = starts == sid
            if not m.any():
                continue
            color = color_of[sid]
            good = m & feas & np.isfinite(y)
            bad = m & ~feas & np.isfinite(y)
            ax.scatter(order[good], y[good], s=14 if sid == -1 else 16,
                       color=color, edgecolors="k", linewidths=0.25, zorder=3)
            ax.scatter(order[bad], y[bad], s=14, marker="x", color=color,
                       linewidths=0.8, alpha=0.55, zorder=2)
            if sid == -1:
                handles.append(Line2D([], [], marker="o", ls="none", color=color,
                                      mec="k", mew=0.25,
                                      label="global sample (%d)" % int(m.sum())))
            elif len(local_ids) <= 9:
                handles.append(Line2D([], [], marker="o", ls="none", color=color,
                                      mec="k", mew=0.25,
                                      label="start %d (%d)" % (sid, int(m.sum()))))
            elif first_local:
                handles.append(Line2D([], [], marker="o", ls="none", color=color,
                                      label="%d local starts (colour = start)"
                                      % len(local_ids)))
            first_local = False
        n_bad = int(np.count_nonzero(~feas & np.isfinite(y)))
        if n_bad:
            handles.append(Line2D([], [], marker="x", ls="none", color="0.3",
                                  label="infeasible (%d)" % n_bad))
        failed = ~np.isfinite(y)
        if failed.any():
            ax.scatter(order[failed], np.full(int(failed.sum()), 0.015), marker="|",
                       s=40, color="C3", transform=ax.get_xaxis_transform(),
                       zorder=6, clip_on=False)
            handles.append(Line2D([], [], marker="|", ls="none", color="C3",
                                  markersize=9,
                                  label="failed, no objective (%d)" % int(failed.sum())))
        run_best = best_so_far(y, feas, opt.sense)
        if np.isfinite(run_best).any():
            line, = ax.step(order, run_best, where="post", color="k", lw=1.6,
                            zorder=4, label="best feasible so far")
            handles.insert(0, line)
        finite = y[np.isfinite(y)]
        if finite.size:  # the data only: failure ticks sit on the axis
            lo, hi = float(finite.min()), float(finite.max())
            span = (hi - lo) or (abs(hi) * 0.1) or 1.0
            ax.set_ylim(lo - 0.06 * span, hi + 0.06 * span)
        ax.set_xlim(-0.5, n - 0.5)
        ax.set_ylabel("%s [%s]" % (long_name, disp.unit))
        ax.set_xlabel("evaluation (in file order: the global sample, then each start)")
    else:
        ax.text(0.5, 0.5, "no evaluations in this file", transform=ax.transAxes,
                ha="center", va="center", color="0.3", fontsize=12)
    if handles:
        side.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, 1.0),
                    borderaxespad=0.0, fontsize=7.5, framealpha=0.95)
    design, source = best_design(opt)
    if design:
        text = "best design (%s)\n" % source + "\n".join(_box_lines(opt, design))
        side.text(0.0, 0.0, text, transform=side.transAxes, ha="left", va="bottom",
                  family="monospace", fontsize=7.5,
                  bbox=dict(boxstyle="round", facecolor="white", edgecolor="0.6"))
    model = opt.attrs.get("model")
    ax.set_title("Optimizer history: %s %s%s" % (opt.sense, oname,
                                                 ", model %s" % model if model else ""),
                 fontsize=11, pad=14)
    return fig, ax, opt


def figure_cmap(n):
    """Colour of the k-th start: tab10 without its grey (the global
    sample's colour) for up to nine starts, else viridis."""
    import matplotlib
    if n <= 9:
        tab = matplotlib.colormaps["tab10"]
        return lambda k: tab(k if k < 7 else k + 1)
    cm = matplotlib.colormaps["viridis"]
    return lambda k: cm(k / max(n - 1, 1))


def print_best(opt):
    design, source = best_design(opt)
    if not design:
        print("no feasible design found")
        return
    print("best design (%s; %s %s):" % (source, opt.sense, opt.objective_name))
    for line in design_lines(opt, design):
        print("  " + line)
    if opt.best_refined:
        print("best design re-run at 4x steps (best_refined):")
        for line in design_lines(opt, opt.best_refined):
            print("  " + line)


def run(args):
    files.check_input(args.file)
    out, fmt = figure.output_path(args, [args.file], figure.default_base(args.file, "opt"))
    fig, _, opt = build_opt(args.file)
    print_best(opt)
    figure.save(fig, out, fmt)
    return 0
