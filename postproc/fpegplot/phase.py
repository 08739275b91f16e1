"""fpeg-plot phase: the paper's Fig. 5, rod velocity against displacement,
one curve per trace CSV (e.g. realgas against otto)."""

import argparse
import os

import numpy as np

from . import figure, files, trace
from .errors import PlotError

DESCRIPTION = """\
Phase portrait: velocity (m/s) against displacement (mm), one curve per trace
CSV from `fpeg run --trace` (the paper's Fig. 5).  Curves are named by the
file's '# model:' comment (else the file name).  --cycles N keeps only the
last N cycles (the limit cycle) of each trace."""

EPILOG = """\
examples:
  fpeg-plot phase otto.csv realgas.csv
  fpeg-plot phase otto.csv realgas.csv --cycles 2 -o fig5.png"""


def add_parser(sub):
    p = sub.add_parser("phase", help="velocity against displacement of trace CSVs",
                       description=DESCRIPTION, epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("files", nargs="+", metavar="FILE.csv",
                   help="trace CSVs from fpeg run --trace")
    p.add_argument("--cycles", type=int, metavar="N",
                   help="plot only the last N cycles of each trace")
    figure.add_output_options(p)
    p.set_defaults(run=run)
    return p


def _velocity(tr):
    if "v" in tr:
        return tr["v"]
    t, x = tr["t"], tr["x"]
    if t.size < 3:
        raise PlotError("'%s' has no column 'v' and too few rows to derive it" % tr.path)
    return np.gradient(x, t)


def last_cycles(v, n):
    """The last n whole cycles of a trace: from the (n+1)-th last right
    turning point (v changes from + to -) to the last one."""
    turns = np.nonzero((v[:-1] > 0) & (v[1:] <= 0))[0]
    if n is None or turns.size <= n:
        return slice(None)
    return slice(int(turns[-n - 1]), int(turns[-1]) + 2)


def build_phase(paths, cycles=None):
    if cycles is not None and cycles < 1:
        raise PlotError("--cycles must be at least 1 (got %d)" % cycles)
    traces = [files.read_csv(p, required=("t", "x")) for p in paths]
    labels = [tr.label for tr in traces]
    fig, ax = figure.new_figure()
    notes = []
    for i, tr in enumerate(traces):
        lab = labels[i]
        if labels.count(lab) > 1 and lab != os.path.basename(tr.path):
            lab = "%s (%s)" % (lab, os.path.basename(tr.path))
        v = _velocity(tr)
        keep = last_cycles(v, cycles)
        status = trace.status_of(tr)
        if status and status != "ok":
            notes.append("%s: %s" % (lab, trace.status_line(status)))
            lab = "%s: %s" % (lab, status)
        ax.plot(tr["x"][keep] * 1e3, v[keep], lw=1.2, color="C%d" % (i % 10),
                label=lab)
        if status and status != "ok":
            trace.mark_status(ax, tr["x"][keep] * 1e3, v[keep], status)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.axvline(0.0, color="0.5", lw=0.6)
    if len({trace.heads(tr)[0] for tr in traces}) == 1:  # one stroke: one set
        richest = max(traces, key=lambda tr: trace.heads(tr)[1] is not None)
        trace.draw_heads(ax, richest, vertical=True)
    else:  # traces of different strokes: each its own heads, dotted
        for i, tr in enumerate(traces):
            ls, _ = trace.heads(tr)
            if ls is not None:
                for sign in (1, -1):
                    ax.axvline(sign * ls * 1e3, color="C%d" % (i % 10), lw=1.2,
                               ls=":", zorder=2)
    ax.set_xlabel("displacement x [mm]")
    ax.set_ylabel("velocity v [m/s]")
    title = "Phase portrait"
    if cycles:
        title += " (last %d cycle%s)" % (cycles, "" if cycles == 1 else "s")
    ax.set_title("\n".join([title] + notes), fontsize=10 if notes else 11)
    ax.legend(loc="best", fontsize=8, framealpha=0.9)
    return fig, ax


def run(args):
    for p in args.files:
        files.check_input(p)
    out, fmt = figure.output_path(args, args.files,
                                  figure.default_base(args.files[0], "phase"))
    fig, _ = build_phase(args.files, args.cycles)
    figure.save(fig, out, fmt)
    return 0
