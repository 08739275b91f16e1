"""fpeg-plot energy: where the fuel energy of one case goes (MODEL.md,
"Losses and the generator circuit"): the fuel heat rate 2 f Q split into wall
heat, exhaust, friction, coil copper loss and the load, as one stacked bar
with kW and percentages, and the same numbers on stdout."""

import argparse
import json
import math

from . import figure, files, units
from .errors import PlotError

DESCRIPTION = """\
Where the fuel energy goes for one case: 2 f Q = p_wall + p_exhaust +
p_friction + p_copper + power (the two balances of MODEL.md).  FILE is the
JSON of `fpeg run --json` (or `fpeg optimize --json`: its best design), or a
sweep file, one cell of which is chosen with --select NAME=VALUE for every
axis (the nearest grid value; a sub-model choice by name, e.g.
combustion=wiebe)."""

EPILOG = """\
examples:
  fpeg run --model realgas --set heat_transfer=hohenberg --json > case.json
  fpeg-plot energy case.json
  fpeg-plot energy map.h5 --select combustion=wiebe mass=5kg -o energy.pdf"""

# The parts, in the order drawn, with their output names and colours.
PARTS = (("wall heat", "p_wall", "#d62728"),
         ("exhaust", "p_exhaust", "#ff7f0e"),
         ("friction", "p_friction", "#8c564b"),
         ("copper", "p_copper", "#9467bd"),
         ("load", "power", "#2ca02c"))
NEEDED = ("f", "q_comb") + tuple(p[1] for p in PARTS)


def add_parser(sub):
    p = sub.add_parser("energy", help="where the fuel energy of a case goes",
                       description=DESCRIPTION, epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", metavar="FILE",
                   help="fpeg run --json output, or a sweep HDF5 file")
    p.add_argument("--select", nargs="+", action="extend", default=[],
                   metavar="NAME=VALUE",
                   help="a sweep file's cell: the grid value nearest VALUE on "
                        "each axis")
    figure.add_output_options(p)
    p.set_defaults(run=run)
    return p


def _case_from_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            d = json.load(f)
    except (OSError, UnicodeDecodeError) as exc:
        raise PlotError("cannot read '%s' (%s)" % (path, exc))
    except json.JSONDecodeError as exc:
        raise PlotError("'%s' is not JSON (%s)" % (path, exc))
    if isinstance(d, dict) and isinstance(d.get("outputs"), dict):
        d = d["outputs"]  # fpeg optimize --json: the best design
    if not isinstance(d, dict):
        raise PlotError("'%s' holds no fpeg result (a JSON object)" % path)
    return d, "%s (%s)" % (d.get("model", "?"), path)


def _flag_names(ds, axis):
    meanings = files.attr_str(ds[axis], "flag_meanings")
    return meanings.split() if meanings else None


def _case_from_sweep(path, selects):
    from .map import parse_selects

    ds = files.open_dataset(path)
    sel = parse_selects(selects)
    axes = [d for d in ds["power"].dims] if "power" in ds else []
    if not axes:
        raise PlotError("'%s' has no variable 'power': not an fpeg sweep file"
                        % path)
    for name in sel:
        if name not in axes:
            raise PlotError("--select %s: not an axis of %s (axes: %s)"
                            % (name, path, ", ".join(axes)))
    index, where = {}, []
    for a in axes:
        coords = files.coord_values(ds, a)
        if a not in sel:
            if coords.size > 1:
                raise PlotError("--select %s=VALUE is needed (%d values in %s)"
                                % (a, coords.size, path))
            index[a] = 0
            continue
        text = sel[a]
        names = _flag_names(ds, a) if a in ds.variables else None
        if names:  # a sub-model choice: by name (or its number)
            if text in names:
                want = float(names.index(text))
            else:
                try:
                    want = float(text)
                except ValueError:
                    raise PlotError("--select %s=%s: not one of %s"
                                    % (a, text, ", ".join(names))) from None
        else:
            unit = files.units_of(ds, a)
            want = units.parse_value(text, unit, "--select %s=%s" % (a, text), a)
        i = min(range(coords.size), key=lambda k: abs(coords[k] - want))
        index[a] = i
        if names and 0 <= int(coords[i]) < len(names):
            where.append("%s = %s" % (a, names[int(coords[i])]))
        else:
            disp = units.display_for(files.units_of(ds, a), a, coords)
            where.append("%s = %s" % (a, disp.fmt(coords[i])))
    case = {}
    for name in NEEDED + ("status",):
        if name in ds.variables:
            case[name] = float(ds[name].isel(index).values)
    if "status" in case:
        table = files.status_table(ds)
        case["status"] = files.status_name(table, int(case["status"]))
    model = files.attr_str(ds, "model", "?")
    return case, "%s, %s" % (model, ", ".join(where) or path)


def shares(case):
    """[(label, W, fraction of 2 f Q)] and 2 f Q; PlotError when the case
    has no energy outputs (it did not converge, or an old file)."""
    missing = [k for k in NEEDED
               if not isinstance(case.get(k), (int, float)) or
               not math.isfinite(case[k])]
    if missing:
        status = case.get("status", "?")
        raise PlotError("the case has no %s (status %s): nothing to split"
                        % (", ".join(missing), status))
    fuel = 2.0 * case["f"] * case["q_comb"]
    if not (math.isfinite(fuel) and fuel > 0):
        raise PlotError("fuel heat rate 2 f Q = %g W: nothing to split" % fuel)
    rows = []
    for label, key, _ in PARTS:
        w = case[key]
        if not math.isfinite(w):
            w = 0.0 if key == "p_copper" else w
        rows.append((label, w, w / fuel))
    return rows, fuel


def build_energy(case, title):
    rows, fuel = shares(case)
    fig, ax = figure.new_figure()
    fig.set_size_inches(8, 3.6)
    left = 0.0
    for (label, w, frac), (_, _, colour) in zip(rows, PARTS):
        width = max(frac, 0.0) * 100.0
        ax.barh([0], [width], left=left, color=colour, edgecolor="white",
                height=0.5, label="%s %.2f kW (%.1f %%)" % (label, w / 1e3,
                                                           100 * frac))
        if width >= 4.0:
            ax.text(left + width / 2, 0, "%s\n%.1f %%" % (label, 100 * frac),
                    ha="center", va="center", fontsize=8, color="white")
        left += width
    rest = 100.0 * (1.0 - sum(r[2] for r in rows))
    ax.set_xlim(0, max(100.0, left))
    ax.set_ylim(-0.6, 0.9)
    ax.set_yticks([])
    ax.set_xlabel("share of the fuel heat rate 2 f Q = %.2f kW [%%]" % (fuel / 1e3))
    note = "" if abs(rest) < 0.05 else " (unaccounted %.2f %%)" % rest
    ax.set_title("Where the fuel energy goes: %s%s" % (title, note), fontsize=10)
    ax.legend(loc="upper center", ncol=3, fontsize=7, frameon=False,
              bbox_to_anchor=(0.5, 1.0))
    return fig, rows, fuel


def run(args):
    files.check_input(args.file)
    with open(args.file, "rb") as f:
        head = f.read(8)
    if head.startswith(b"\x89HDF"):
        case, title = _case_from_sweep(args.file, args.select)
    else:
        if args.select:
            raise PlotError("--select applies to sweep files; '%s' is one case"
                            % args.file)
        case, title = _case_from_json(args.file)
    out, fmt = figure.output_path(args, [args.file],
                                  figure.default_base(args.file, "energy"))
    fig, rows, fuel = build_energy(case, title)
    print("fuel heat rate 2 f Q  %10.2f W  100.0 %%" % fuel)
    for label, w, frac in rows:
        print("  %-18s %10.2f W  %5.1f %%" % (label, w, 100 * frac))
    figure.save(fig, out, fmt)
    return 0
