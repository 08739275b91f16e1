"""Figures and where they go: one size and style for every plot, the output
path rules (default name, format, never over an input)."""

import os
import warnings

import matplotlib

matplotlib.use("Agg")

from matplotlib.figure import Figure  # noqa: E402  (after the backend)

from .errors import PlotError  # noqa: E402

WIDTH_IN, HEIGHT_IN, DPI = 8.0, 6.0, 150  # PNG: 1200 x 900 pixels
FORMATS = ("png", "pdf", "svg")

# Shading of cases that did not finish ok, by status name.
STATUS_STYLE = {
    "not_converged": ("#e6a700", ".."),
    "collision": ("#d62728", "xx"),
    "stalled": ("#7f7f7f", "//"),
    "nonfinite": ("#9467bd", "\\\\"),
    "invalid": ("#333333", "++"),
    "out_of_range": ("#8c564b", "--"),
}
UNKNOWN_STYLE = ("#000000", "oo")
STATUS_MARKER = {
    "not_converged": "s", "collision": "X", "stalled": "v", "nonfinite": "D",
    "invalid": "P", "out_of_range": "^",
}


def status_style(name):
    return STATUS_STYLE.get(name, UNKNOWN_STYLE)


def wrap_items(items, width):
    """'a, b, c' broken into lines of at most `width` characters between
    items only (an item is never split)."""
    lines, cur = [], ""
    for item in items:
        add = item if not cur else cur + ", " + item
        if cur and len(add) > width:
            lines.append(cur + ",")
            cur = item
        else:
            cur = add
    if cur:
        lines.append(cur)
    return "\n".join(lines)


def new_figure():
    """An 8 x 6 in figure at 150 dpi with one gridded axes."""
    fig = Figure(figsize=(WIDTH_IN, HEIGHT_IN), dpi=DPI)
    ax = fig.add_subplot(1, 1, 1)
    ax.grid(True, linestyle=":", linewidth=0.6, alpha=0.6)
    ax.set_axisbelow(True)
    return fig, ax


def add_output_options(parser):
    parser.add_argument("-o", "--output", metavar="OUT",
                        help="output file (default: INPUT-STEM_<command>.png in "
                             "the current directory); the extension picks the format")
    parser.add_argument("--format", choices=FORMATS,
                        help="output format (default: from -o, else png)")


def output_path(args, inputs, default_base):
    """The path to write and its format.  `default_base` is the default file
    name without extension.  Refuses to write over any input file."""
    fmt = args.format
    out = args.output
    if out:
        _refuse_inputs(out, inputs)
        ext = os.path.splitext(out)[1].lower().lstrip(".")
        if ext in FORMATS:
            if fmt and fmt != ext:
                raise PlotError("-o %s asks for %s but --format is %s"
                                % (out, ext, fmt))
            fmt = ext
        elif ext:
            raise PlotError("-o %s: unsupported format '%s' (formats: %s)"
                            % (out, ext, ", ".join(FORMATS)))
        else:
            fmt = fmt or "png"
            out = "%s.%s" % (out, fmt)
    else:
        fmt = fmt or "png"
        out = "%s.%s" % (default_base, fmt)
    _refuse_inputs(out, inputs)
    parent = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(parent):
        raise PlotError("cannot write '%s': directory '%s' does not exist"
                        % (out, os.path.dirname(out) or "."))
    return out, fmt


def _refuse_inputs(out, inputs):
    for inp in inputs:
        same = os.path.abspath(out) == os.path.abspath(inp)
        if not same and os.path.exists(out) and os.path.exists(inp):
            same = os.path.samefile(out, inp)
        if same:
            raise PlotError("refusing to write the plot over the input file '%s' "
                            "(choose another -o)" % inp)


def default_base(path, command, var=None):
    """INPUT-STEM_<command>[_var], in the current directory."""
    stem = os.path.splitext(os.path.basename(path))[0]
    return "%s_%s%s" % (stem, command, "_" + var if var else "")


def save(fig, out, fmt):
    if not getattr(fig, "fpeg_layout_done", False):  # a figure laid out by hand
        with warnings.catch_warnings():  # a layout it cannot improve is no error
            warnings.simplefilter("ignore")
            fig.tight_layout()
    try:
        fig.savefig(out, format=fmt, dpi=DPI)
    except OSError as exc:
        raise PlotError("cannot write '%s' (%s)" % (out, exc.strerror or exc))
    print("wrote %s" % out)
