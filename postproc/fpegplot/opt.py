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


def build_opt(path):
    """(fig, ax) of the history; prints nothing."""
    opt = load(path)
    obj = objective_values(opt)
    fig, ax = figure.new_figure()
    oname = opt.objective_name
    ounit = objective_unit(opt)
    long_name = opt.long_name(oname) if oname != "objective" else "objective"
    if obj is not None and obj.size:
        n = obj.size
        order = (np.asarray(opt.evals["eval_index"], dtype=float)
                 if "eval_index" in opt.evals and len(opt.evals["eval_index"]) == n
                 else np.arange(n, dtype=float))
        disp = units.display_for(ounit, oname, obj)
        y = disp(obj)
        feas = feasible_mask(opt, n)
        starts = (np.asarray(opt.evals["start"]).astype(int)
                  if "start" in opt.evals and len(opt.evals["start"]) == n
                  else np.zeros(n, int))
        ids = sorted(set(starts.tolist()))
        cmap = figure_cmap(len(ids))
        handles = []
        for k, sid in enumerate(ids):
            color = cmap(k)
            m = starts == sid
            good = m & feas & np.isfinite(y)
            bad = m & ~feas & np.isfinite(y)
            ax.scatter(order[good], y[good], s=18, color=color, edgecolors="k",
                       linewidths=0.3, zorder=3)
            ax.scatter(order[bad], y[bad], s=26, marker="x", color=color,
                       linewidths=1.0, zorder=3)
            if len(ids) <= 10:
                handles.append(Line2D([], [], marker="o", ls="none", color=color,
                                      mec="k", mew=0.3, label="start %d" % sid))
        if len(ids) > 10:
            handles.append(Line2D([], [], marker="o", ls="none", color=cmap(0),
                                  label="%d starts (colour = start)" % len(ids)))
        n_bad = int(np.count_nonzero(~feas & np.isfinite(y)))
        if n_bad:
            handles.append(Line2D([], [], marker="x", ls="none", color="0.3",
                                  label="infeasible (%d)" % n_bad))
        failed = ~np.isfinite(y)
        if failed.any():
            ax.scatter(order[failed], np.full(int(failed.sum()), 0.02), marker="|",
                       s=60, color="C3", transform=ax.get_xaxis_transform(), zorder=6)
            handles.append(Line2D([], [], marker="|", ls="none", color="C3",
                                  markersize=10,
                                  label="failed, no objective (%d)" % int(failed.sum())))
        run_best = best_so_far(y, feas, opt.sense)
        if np.isfinite(run_best).any():
            line, = ax.step(order, run_best, where="post", color="k", lw=1.5, zorder=4,
                            label="best feasible so far")
            handles.insert(0, line)
        finite = y[np.isfinite(y)]
        if finite.size:  # an empty band where the legend and the design box sit
            lo, hi = float(finite.min()), float(finite.max())
            span = (hi - lo) or (abs(hi) * 0.1) or 1.0
            if opt.sense == "maximize":
                ax.set_ylim(lo - 0.5 * span, hi + 0.08 * span)
            else:
                ax.set_ylim(lo - 0.08 * span, hi + 0.5 * span)
        ax.set_ylabel("%s: %s [%s]" % ("objective", long_name, disp.unit))
        ax.set_xlabel("evaluation")
        ax.legend(handles=handles, loc="lower right" if opt.sense == "maximize"
                  else "upper right", fontsize=8, framealpha=0.9)
    else:
        ax.text(0.5, 0.5, "no evaluations in this file", transform=ax.transAxes,
                ha="center", va="center", color="0.3", fontsize=12)
    design, source = best_design(opt)
    if design:
        text = "best design (%s)\n" % source + "\n".join(design_lines(opt, design))
        ax.text(0.02, 0.02 if opt.sense == "maximize" else 0.98, text,
                transform=ax.transAxes, ha="left",
                va="bottom" if opt.sense == "maximize" else "top",
                family="monospace", fontsize=8, zorder=5,
                bbox=dict(boxstyle="round", facecolor="white", alpha=0.9,
                          edgecolor="0.6"))
    model = opt.attrs.get("model")
    ax.set_title("Optimizer history: %s %s%s" % (opt.sense, oname,
                                                 ", model %s" % model if model else ""),
                 fontsize=11)
    return fig, ax, opt


def figure_cmap(n):
    """Colour of the k-th start: tab10 for up to ten starts, else viridis."""
    import matplotlib
    if n <= 10:
        return matplotlib.colormaps["tab10"]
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
