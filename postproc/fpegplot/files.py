"""Reading fpeg's files: sweep grids and case lists (netCDF-4/HDF5 through
xarray), optimizer histories (HDF5) and trace CSVs."""

import csv
import io
import math
import os
import re
import warnings

import numpy as np

from . import units
from .errors import PlotError, not_found

STATUS_NAMES = ("ok", "not_converged", "collision", "stalled", "nonfinite",
                "invalid", "out_of_range")

_ENGINES = ("h5netcdf", "netcdf4")


def _one_line(exc):
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 160 else text[:157] + "..."


def check_input(path):
    if not os.path.exists(path):
        raise PlotError("file '%s' does not exist" % path)
    if os.path.isdir(path):
        raise PlotError("'%s' is a directory, not a file" % path)
    if not os.access(path, os.R_OK):
        raise PlotError("file '%s' is not readable" % path)


def open_dataset(path, group=None, engines=_ENGINES):
    """The whole file (or one group) as an in-memory xarray Dataset.  Tries
    h5netcdf first, netCDF4 second; a file neither can read is a PlotError
    naming the file."""
    import xarray as xr

    check_input(path)
    problems = []
    for engine in engines:
        kwargs = {"phony_dims": "sort"} if engine == "h5netcdf" else {}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                with xr.open_dataset(path, engine=engine, group=group,
                                     decode_times=False, decode_timedelta=False,
                                     **kwargs) as ds:
                    return ds.load()
        except Exception as exc:  # each engine fails in its own way
            problems.append("%s: %s" % (engine, _one_line(exc)))
    where = "'%s'" % path if group is None else "group '%s' of '%s'" % (group, path)
    raise PlotError("cannot read %s as an fpeg HDF5/netCDF file (%s)"
                    % (where, "; ".join(problems)))


def attr_value(value):
    """Attribute value as plain Python: str for strings, float/int for
    scalars, list for arrays."""
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "SO" or value.dtype.kind == "U":
            items = [attr_value(v) for v in value.ravel()]
            return items[0] if len(items) == 1 else items
        if value.size == 1:
            return value.ravel()[0].item()
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def attr(obj, key, default=None):
    """obj.attrs[key] as plain Python, or `default`."""
    attrs = getattr(obj, "attrs", obj)
    if key not in attrs:
        return default
    return attr_value(attrs[key])


def attr_str(obj, key, default=None):
    v = attr(obj, key, default)
    if v is None:
        return default
    if isinstance(v, list):
        return " ".join(str(x) for x in v)
    return str(v)


def kind_of(ds):
    """'grid', 'cases' or 'optimize': the file's `kind`, else guessed."""
    k = attr_str(ds, "kind")
    if k:
        return k.strip().lower()
    dims = set(ds.dims)
    if "eval" in dims or attr(ds, "objective") is not None:
        return "optimize"
    if "case" in dims:
        return "cases"
    return "grid"


def status_table(ds, var="status"):
    """{flag value: name} from the status variable's CF flag attributes
    (fpeg's list when they are missing or inconsistent)."""
    table = dict(enumerate(STATUS_NAMES))
    if var not in ds.variables:
        return table
    values = attr(ds[var], "flag_values")
    meanings = attr_str(ds[var], "flag_meanings")
    if values is None or not meanings:
        return table
    values = values if isinstance(values, list) else [values]
    names = meanings.split()
    if len(names) != len(values):
        return table
    return {int(v): n for v, n in zip(values, names)}


def spec_parameters(ds):
    """[(name, SI value or None, text)] of the `parameters:` section of the
    spec stored in a file's `spec` attribute, in the order written; [] when
    the file has no spec or it cannot be read (python3-yaml missing)."""
    text = attr_str(ds, "spec")
    if not text:
        return []
    try:
        import yaml
        doc = yaml.safe_load(text)
    except Exception:  # no yaml module, or text this reader does not take
        return []
    params = doc.get("parameters") if isinstance(doc, dict) else None
    if not isinstance(params, dict):
        return []
    out = []
    for name, value in params.items():
        name = str(name)
        si = None
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            si = float(value)
        elif isinstance(value, str) and units.known_unit(name):
            try:
                si = units.parse_value(value, units.known_unit(name), name, name)
            except PlotError:
                si = None
        out.append((name, si, str(value)))
    return out


def params_line(line):
    """{name: float} of a trace's '# params: k=v ...' line."""
    out = {}
    for word in (line or "").split():
        key, eq, value = word.partition("=")
        if eq:
            try:
                out[key] = float(value)
            except ValueError:
                pass
    return out


def status_codes(da):
    """Status as an int array (-1 where the file holds a fill value / NaN)."""
    return status_codes_array(np.asarray(da.values))


def status_codes_array(arr):
    """status_codes of a plain array."""
    arr = np.asarray(arr)
    if arr.dtype.kind == "f":
        out = np.full(arr.shape, -1, dtype=int)
        good = np.isfinite(arr)
        out[good] = arr[good].astype(int)
        return out
    return arr.astype(int)


def status_name(table, code):
    return table.get(int(code), "unknown(%d)" % int(code))


def units_of(ds, name):
    """The SI unit of a variable: its `units` attribute, else fpeg's table."""
    if name in ds.variables:
        u = attr_str(ds[name], "units")
        if u is not None:
            return units.normalise_unit(u)
    return units.known_unit(name)


def long_name_of(ds, name):
    if name in ds.variables:
        ln = attr_str(ds[name], "long_name")
        if ln:
            return ln
    return units.known_long_name(name) or name


def coord_values(ds, dim):
    """Coordinate values of a dimension (its index when it has none)."""
    if dim in ds.variables:
        return np.asarray(ds[dim].values, dtype=float)
    return np.arange(ds.sizes[dim], dtype=float)


def data_variables(ds):
    """Names of numeric data variables, in file order."""
    names = []
    for name, var in ds.data_vars.items():
        if var.dtype.kind in "fiub":
            names.append(str(name))
    return names


def check_variable(ds, name, path):
    if name not in ds.variables or name in ds.dims:
        raise not_found("variable", name, "in %s" % path, "variables",
                        data_variables(ds))
    if ds[name].dtype.kind not in "fiub":
        raise PlotError("variable '%s' in %s is not numeric" % (name, path))


# ---------------------------------------------------------------------------
# Optimizer files


class OptFile:
    """What an optimizer file holds, as far as it holds it."""

    def __init__(self):
        self.attrs = {}       # root attributes
        self.evals = {}       # name -> 1-D array over evaluations
        self.eval_attrs = {}  # name -> attributes
        self.best = {}        # name -> SI value
        self.best_refined = {}

    def unit(self, name):
        u = self.eval_attrs.get(name, {}).get("units")
        if u is not None:
            return units.normalise_unit(u)
        return units.known_unit(name)

    def long_name(self, name):
        ln = self.eval_attrs.get(name, {}).get("long_name")
        return ln or units.known_long_name(name) or name

    @property
    def variables(self):
        v = self.attrs.get("variables")
        if isinstance(v, list):
            return [str(x) for x in v]
        return str(v).split() if v else []

    @property
    def objective_name(self):
        return str(self.attrs.get("objective") or "objective")

    @property
    def sense(self):
        s = str(self.attrs.get("sense") or "maximize").lower()
        return "minimize" if s.startswith("min") else "maximize"

    @property
    def count(self):
        return max((len(v) for v in self.evals.values()), default=0)


def _plain_attrs(h5obj):
    return {str(k): attr_value(v) for k, v in h5obj.attrs.items()}


def _h5_table(group):
    """1-D datasets of an h5py group, read without xarray (tolerant path)."""
    import h5py

    table, attrs = {}, {}
    for name, obj in group.items():
        if isinstance(obj, h5py.Dataset) and obj.ndim == 1 and obj.dtype.kind in "fiub":
            table[name] = np.asarray(obj[()])
            attrs[name] = _plain_attrs(obj)
    return table, attrs


def _design(group):
    """A design group: its attributes plus any scalar datasets in it."""
    import h5py

    out = {}
    for k, v in group.attrs.items():
        v = attr_value(v)
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            out[str(k)] = float(v)
    for name, obj in group.items():
        if isinstance(obj, h5py.Dataset) and obj.size == 1 and obj.dtype.kind in "fiub":
            out[name] = float(np.asarray(obj[()]).ravel()[0])
    return out


def read_opt(path):
    """An OptFile.  The evaluations come from a group or a dimension `eval`
    (xarray, so units attributes are kept), falling back to h5py."""
    import h5py

    check_input(path)
    opt = OptFile()
    try:
        with h5py.File(path, "r") as f:
            opt.attrs = _plain_attrs(f)
            ev = f.get("eval")
            has_group = isinstance(ev, h5py.Group)
            for key, target in (("best", "best"), ("best_refined", "best_refined")):
                g = f.get(key)
                if isinstance(g, h5py.Group):
                    setattr(opt, target, _design(g))
            fallback = _h5_table(ev) if has_group else _h5_table(f)
    except OSError as exc:
        raise PlotError("cannot read '%s' as an fpeg HDF5 file (%s)"
                        % (path, _one_line(exc)))
    try:
        ds = open_dataset(path, group="eval" if has_group else None)
        for name, var in ds.variables.items():
            over_eval = has_group or var.dims == ("eval",)  # a group's 1-D variables
            if var.ndim == 1 and over_eval and var.dtype.kind in "fiub":
                opt.evals[str(name)] = np.asarray(var.values)
                opt.eval_attrs[str(name)] = {k: attr_value(v) for k, v in var.attrs.items()}
    except PlotError:
        pass
    if not opt.evals:
        opt.evals, opt.eval_attrs = fallback
        if not has_group:  # root datasets of one common length only
            n = max((len(v) for v in opt.evals.values()), default=0)
            opt.evals = {k: v for k, v in opt.evals.items() if len(v) == n}
    return opt


# ---------------------------------------------------------------------------
# CSV traces and measured data

_COLUMN = re.compile(r"^\s*([^\[\(]+?)\s*(?:[\[\(]\s*([^\]\)]*?)\s*[\]\)])?\s*$")


class Trace:
    """A CSV table: columns in SI, its `# key: value` comment lines."""

    def __init__(self, path, meta, columns):
        self.path = path
        self.meta = meta
        self.columns = columns

    def __contains__(self, name):
        return name in self.columns

    def __getitem__(self, name):
        return self.columns[name]

    @property
    def label(self):
        model = self.meta.get("model")
        return model if model else os.path.basename(self.path)


def _split(line, delim):
    if delim is None:
        return line.split()
    return next(csv.reader(io.StringIO(line), delimiter=delim))


def read_csv(path, required=("t", "x"), aliases=None):
    """Reads a trace or measured-data CSV.  Comment lines start with '#'
    (`# key: value` become metadata); the first other line is the header;
    a header may carry units in brackets (`t[s]`, `x [mm]`), converted to SI.
    `aliases` maps other header names onto required ones (time -> t)."""
    check_input(path)
    aliases = aliases or {}
    meta = {}
    try:
        with open(path, "r", encoding="utf-8-sig", errors="replace") as fh:
            lines = fh.read().splitlines()
    except OSError as exc:
        raise PlotError("cannot read '%s' (%s)" % (path, _one_line(exc)))
    header, header_no, rows = None, 0, []
    delim = ","
    for no, raw in enumerate(lines, 1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            body = line.lstrip("#").strip()
            if ":" in body:  # before the header, and fpeg's "# status:" after the data
                key, _, value = body.partition(":")
                meta.setdefault(key.strip().lower(), value.strip())
            continue
        if header is None:
            delim = next((d for d in (",", ";", "\t") if d in line), None)
            header, header_no = [h.strip() for h in _split(line, delim)], no
            continue
        rows.append((no, line))
    if header is None:
        raise PlotError("'%s' has no header line (expected e.g. 't,x,v,p_l,p_r')" % path)
    names, factors = [], []
    for h in header:
        m = _COLUMN.match(h)
        name = (m.group(1) if m else h).strip()
        unit = m.group(2) if m else None
        name = aliases.get(name.lower(), name)
        what = "%s:%d: column '%s'" % (path, header_no, h)
        if unit:
            si, factor, offset = units.column_unit_factor(unit, what)
            expect = units.known_unit(name) or {"t": "s", "x": "m", "v": "m/s",
                                               "p_l": "Pa", "p_r": "Pa"}.get(name)
            if expect is not None and si != expect:
                raise PlotError("%s: unit '%s' is %s, but %s is in %s"
                                % (what, unit, units.dim_word(si), name, expect))
            factors.append((factor, offset))
        else:
            factors.append((1.0, 0.0))
        names.append(name)
    for need in required:
        if need not in names:
            raise not_found("column", need, "in %s" % path, "columns", header)
    data = np.full((len(rows), len(names)), np.nan)
    for i, (no, line) in enumerate(rows):
        cells = _split(line, delim)
        if len(cells) != len(names):
            raise PlotError("%s:%d: %d values, but the header has %d columns"
                            % (path, no, len(cells), len(names)))
        for j, cell in enumerate(cells):
            try:
                data[i, j] = float(cell)
            except ValueError:
                raise PlotError("%s:%d: '%s' in column '%s' is not a number"
                                % (path, no, cell.strip(), header[j]))
    if not rows:
        raise PlotError("'%s' has a header but no data rows" % path)
    columns = {}
    for j, name in enumerate(names):
        factor, offset = factors[j]
        columns[name] = data[:, j] * factor + offset
    t = columns.get("t")
    if t is not None and not np.all(np.isfinite(t)):
        raise PlotError("'%s': column 't' holds non-numbers" % path)
    return Trace(path, meta, columns)


def read_trace(path):
    return read_csv(path, required=("t", "x"))


def read_measured(path):
    return read_csv(path, required=("t", "x"),
                    aliases={"time": "t", "displacement": "x", "position": "x"})


def turning_point_period(t, x, v):
    """The period [s] of an fpeg trace's last cycle: fpeg writes each turning
    point exactly (v = 0), and the run ends on the limit cycle, so the time
    between its last two right turning points is the limit-cycle period.
    None when the trace has fewer than two."""
    t, x, v = (np.asarray(a, dtype=float) for a in (t, x, v))
    tp = np.flatnonzero((v == 0.0) & (x > 0.0) & np.isfinite(t))
    if tp.size < 2:
        return None
    period = float(t[tp[-1]] - t[tp[-2]])
    return period if period > 0 and math.isfinite(period) else None


def period_estimate(t, x, last=6):
    """Mean period [s] over the last `last` upward crossings of the mean,
    with hysteresis (robust to noise in measured data); None if fewer than
    two crossings."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    good = np.isfinite(t) & np.isfinite(x)
    t, x = t[good], x[good]
    if t.size < 8:
        return None
    tail = x[x.size // 2:]
    mid = float(np.mean(tail))
    band = 0.3 * float(np.std(tail))
    if not band > 0:
        return None
    crossings, armed = [], False
    for i in range(1, x.size):
        if x[i] < mid - band:
            armed = True
        elif armed and x[i] >= mid:  # x[i-1] < mid: the first point past it
            frac = (mid - x[i - 1]) / (x[i] - x[i - 1])
            crossings.append(t[i - 1] + frac * (t[i] - t[i - 1]))
            armed = False
    if len(crossings) < 2:
        return None
    c = crossings[-last:]
    period = (c[-1] - c[0]) / (len(c) - 1)
    return period if period > 0 and math.isfinite(period) else None
