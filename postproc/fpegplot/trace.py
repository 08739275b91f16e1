"""fpeg-plot trace: the paper's Fig. 4, rod displacement against time from
`fpeg run --trace FILE.csv`, with measured data overlaid (--compare)."""

import argparse
import os

import numpy as np

from . import figure, files, units

DESCRIPTION = """\
Displacement (mm) against time of a trace written by `fpeg run --trace
FILE.csv` (the paper's Fig. 4).  --compare overlays measured data: a CSV with
columns t and x; units in brackets (t[ms], x[mm]) are converted, bare columns
are SI (s, m)."""

EPILOG = """\
examples:
  fpeg-plot trace run.csv
  fpeg-plot trace run.csv --compare jia2016.csv -o fig4.pdf"""


def add_parser(sub):
    p = sub.add_parser("trace", help="displacement against time of a trace CSV",
                       description=DESCRIPTION, epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", help="trace CSV from fpeg run --trace")
    p.add_argument("--compare", metavar="DATA.csv",
                   help="measured data (columns t and x) to overlay")
    figure.add_output_options(p)
    p.set_defaults(run=run)
    return p


def time_scale(*spans):
    """('ms', 1e3) for traces shorter than 2 s, else ('s', 1)."""
    span = max((s for s in spans if np.isfinite(s)), default=0.0)
    return ("ms", 1e3) if span < 2.0 else ("s", 1.0)


def _span(t):
    t = t[np.isfinite(t)]
    return float(t.max() - min(0.0, t.min())) if t.size else 0.0


def frequency_text(trace_or_t, x=None):
    """' (f = 21.37 Hz)': from the exact turning points (v = 0) of an fpeg
    trace, whose last cycle is the limit cycle (the engine's restarts make
    the earlier ones a transient), else estimated from the crossings of
    measured data (a trace without v, or arrays t and x)."""
    period = None
    if x is None:
        t, x = trace_or_t["t"], trace_or_t["x"]
        try:
            period = files.turning_point_period(t, x, trace_or_t["v"])
        except (KeyError, ValueError):
            period = None
    else:
        t = trace_or_t
    if period is None:
        period = files.period_estimate(t, x)
    return " (f = %.2f Hz)" % (1.0 / period) if period else ""


KEY_PARAMS = ("p_intake", "stroke", "compression_ratio", "mass", "load", "eta_comb")


def params_text(params, width=90):
    """The key parameters of a trace's '# params: k=v ...' line in display
    units ('p_intake = 1.013 bar, stroke = 35 mm, ...'), wrapped at `width`;
    the raw line, shortened, when it is not in that form."""
    if not params:
        return ""
    pairs = files.params_line(params)
    shown = []
    for key in KEY_PARAMS:
        if key == "eta_comb" and pairs.get(key) == 1.0:
            continue  # the default; worth showing only when changed
        if key in pairs and np.isfinite(pairs[key]):
            disp = units.display_for(units.known_unit(key), key, [pairs[key]])
            shown.append("%s = %s" % (key, disp.fmt(pairs[key])))
    if not shown:
        return params if len(params) <= width else params[:width - 3] + "..."
    return figure.wrap_items(shown, width)


def heads(tr):
    """(stroke, min_clearance) in m from the trace's '# params:' line; None
    where the line does not give them."""
    pairs = files.params_line(tr.meta.get("params"))
    ls = pairs.get("stroke")
    mc = pairs.get("min_clearance")
    ok = lambda v: v is not None and np.isfinite(v) and v > 0  # noqa: E731
    return (ls if ok(ls) else None), (mc if ok(mc) else None)


STATUS_NOTE = {
    "collision": "the rod reached a head: gap below min_clearance",
    "stalled": "the oscillation died out",
    "not_converged": "no limit cycle within max_cycles",
    "nonfinite": "the state became NaN or infinite",
    "invalid": "the case failed validation",
    "out_of_range": "the state left the model's range",
}


def status_of(tr):
    """The run's status from the trace's '# status:' line, or None."""
    st = tr.meta.get("status")
    return st.split()[0] if st else None


def status_line(status):
    """'status: collision (the rod reached a head ...)' for a title; '' for
    ok or no status."""
    if not status or status == "ok":
        return ""
    note = STATUS_NOTE.get(status)
    return "status: %s%s" % (status, " (%s)" % note if note else "")


def mark_status(ax, xs, ys, status):
    """Marks where a run that did not finish ok stopped: its last point."""
    if not status or status == "ok":
        return None
    color, _ = figure.status_style(status)
    good = np.isfinite(xs) & np.isfinite(ys)
    if not good.any():
        return None
    i = np.nonzero(good)[0][-1]
    h, = ax.plot([xs[i]], [ys[i]], marker=figure.STATUS_MARKER.get(status, "o"),
                 ms=10, color=color, mec="k", mew=0.6, ls="none", zorder=6,
                 label="run ended: %s" % status)
    return h


def draw_heads(ax, tr, vertical=False):
    """The cylinder heads at x = +/- stroke (solid) and the closest allowed
    approach, +/- (stroke - min_clearance) (dashed), in mm."""
    ls, mc = heads(tr)
    if ls is None:
        return
    line = ax.axvline if vertical else ax.axhline
    for sign in (1, -1):
        line(sign * ls * 1e3, color="0.15", lw=1.6, zorder=2,
             label="head, x = \u00b1stroke" if sign > 0 else None)
        if mc is not None:
            line(sign * (ls - mc) * 1e3, color="0.15", lw=0.8, ls="--", zorder=2,
                 label="\u00b1(stroke \u2212 min_clearance)" if sign > 0 else None)


def build_trace(path, compare=None):
    """(fig, ax) of the displacement plot."""
    tr = files.read_trace(path)
    meas = files.read_measured(compare) if compare else None
    unit, scale = time_scale(_span(tr["t"]), _span(meas["t"]) if meas else 0.0)
    fig, ax = figure.new_figure()
    model = tr.meta.get("model")
    name = "fpeg %s" % model if model else os.path.basename(path)
    ax.plot(tr["t"] * scale, tr["x"] * 1e3, color="C0", lw=1.3,
            label="%s%s" % (name, frequency_text(tr)), zorder=3)
    if meas is not None:
        style = dict(color="k", lw=0.9, ls="--", zorder=2)
        if meas["t"].size <= 300:
            style.update(marker="o", ms=3, mfc="none")
        ax.plot(meas["t"] * scale, meas["x"] * 1e3,
                label="measured, %s%s" % (os.path.basename(compare),
                                          frequency_text(meas)), **style)
    ax.axhline(0.0, color="0.5", lw=0.6)
    draw_heads(ax, tr)
    status = status_of(tr)
    mark_status(ax, tr["t"] * scale, tr["x"] * 1e3, status)
    ls, _ = heads(tr)
    if ls is not None:  # the heads in view, with a margin
        ax.set_ylim(-1.12 * ls * 1e3, 1.12 * ls * 1e3)
    ax.set_xlabel("time [%s]" % unit)
    ax.set_ylabel("displacement x [mm]")
    title = "Rod displacement" + (": model %s" % model if model else "")
    if status_line(status):
        title += "\n" + status_line(status)
    params = params_text(tr.meta.get("params"))
    if params:
        title += "\n" + params
    ax.set_title(title, fontsize=10)
    ax.legend(loc="best", fontsize=8, framealpha=0.9)
    return fig, ax


def run(args):
    inputs = [args.file] + ([args.compare] if args.compare else [])
    for p in inputs:
        files.check_input(p)
    out, fmt = figure.output_path(args, inputs, figure.default_base(args.file, "trace"))
    fig, _ = build_trace(args.file, args.compare)
    figure.save(fig, out, fmt)
    return 0
