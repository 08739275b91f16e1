"""fpeg-plot trace: the paper's Fig. 4, rod displacement against time from
`fpeg run --trace FILE.csv`, with measured data overlaid (--compare)."""

import argparse
import os
import textwrap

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
    t = trace_or_t if x is not None else trace_or_t["t"]
    x = x if x is not None else trace_or_t["x"]
    period = files.period_estimate(t, x)
    return " (f = %.2f Hz)" % (1.0 / period) if period else ""


KEY_PARAMS = ("p_intake", "stroke", "compression_ratio", "mass", "load", "eta_comb")


def params_text(params, width=90):
    """The key parameters of a trace's '# params: k=v ...' line in display
    units ('p_intake = 1.013 bar, stroke = 35 mm, ...'), wrapped at `width`;
    the raw line, shortened, when it is not in that form."""
    if not params:
        return ""
    pairs = {}
    for word in params.split():
        key, eq, value = word.partition("=")
        try:
            if eq:
                pairs[key] = float(value)
        except ValueError:
            pass
    shown = []
    for key in KEY_PARAMS:
        if key == "eta_comb" and pairs.get(key) == 1.0:
            continue  # the default; worth showing only when changed
        if key in pairs and np.isfinite(pairs[key]):
            disp = units.display_for(units.known_unit(key), key, [pairs[key]])
            shown.append("%s = %s" % (key, disp.fmt(pairs[key])))
    if not shown:
        return params if len(params) <= width else params[:width - 3] + "..."
    keep = [item.replace(" ", "\u00a0") for item in shown]  # break between items only
    return "\n".join(textwrap.wrap(", ".join(keep), width))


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
    ax.set_xlabel("time [%s]" % unit)
    ax.set_ylabel("displacement x [mm]")
    title = "Rod displacement" + (": model %s" % model if model else "")
    params = params_text(tr.meta.get("params"))
    if params:
        title += "\n" + params
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper right", fontsize=9, framealpha=0.9)
    return fig, ax


def run(args):
    inputs = [args.file] + ([args.compare] if args.compare else [])
    for p in inputs:
        files.check_input(p)
    out, fmt = figure.output_path(args, inputs, figure.default_base(args.file, "trace"))
    fig, _ = build_trace(args.file, args.compare)
    figure.save(fig, out, fmt)
    return 0
