"""fpeg.run, fpeg.run_batch, fpeg.sweep and fpeg.optimize over libfpeg."""

import ctypes
import json
import os
import shutil
import tempfile

from . import _lib
from .errors import FpegInputError, from_code

ERRLEN = 4096


def _raise(rc, err):
    L = _lib.lib()
    raise from_code(rc, _lib.text(L.fpeg_err_name(rc)), _lib.text(err.value))


class _Tables:
    """Names, units and defaults the library reports at run time."""

    def __init__(self):
        L = _lib.lib()
        self.params = [_lib.text(L.fpeg_api_param_name(i))
                       for i in range(L.fpeg_api_param_count())]
        self.param_units = [_lib.text(L.fpeg_api_param_unit(i))
                            for i in range(len(self.params))]
        self.outputs = [_lib.text(L.fpeg_api_output_name(i))
                        for i in range(L.fpeg_api_output_count())]
        self.output_units = [_lib.text(L.fpeg_api_output_unit(i))
                             for i in range(len(self.outputs))]
        self.output_long_names = [_lib.text(L.fpeg_api_output_long_name(i))
                                  for i in range(len(self.outputs))]
        self.integrator = [_lib.text(L.fpeg_api_integrator_name(i))
                           for i in range(L.fpeg_api_integrator_count())]
        self.models = [_lib.text(L.fpeg_model_str(i))
                       for i in range(L.fpeg_api_model_count())]
        self.statuses = [_lib.text(L.fpeg_status_str(i))
                         for i in range(L.fpeg_api_status_count())]
        d = (ctypes.c_double * len(self.params))()
        L.fpeg_api_params_default(d)
        self.param_defaults = list(d)
        d = (ctypes.c_double * len(self.integrator))()
        L.fpeg_api_integrator_default(d)
        self.integrator_defaults = list(d)


_TABLES = None


def tables():
    global _TABLES
    if _TABLES is None:
        _TABLES = _Tables()
    return _TABLES


def _model_id(model):
    L = _lib.lib()
    m = L.fpeg_model_find(str(model).encode())
    if m < 0:
        raise FpegInputError("unknown model '%s' (models: %s)"
                             % (model, ", ".join(tables().models)))
    return m


def parse_param(name, value):
    """(id, SI float) of a parameter value: a number is SI, a string may
    carry a unit ("30 mm").  The library's message on error."""
    L = _lib.lib()
    pid = ctypes.c_int()
    si = ctypes.c_double()
    err = ctypes.create_string_buffer(ERRLEN)
    text = value if isinstance(value, str) else repr(float(value))
    rc = L.fpeg_api_param_parse(str(name).encode(), text.encode(),
                                ctypes.byref(pid), ctypes.byref(si), err, ERRLEN)
    if rc:
        _raise(rc, err)
    if not isinstance(value, str):
        return pid.value, float(value)  # exactly the caller's double
    return pid.value, si.value


def _split(kwargs, integrator):
    """Parameter and integrator settings out of keyword arguments."""
    t = tables()
    integ = dict(integrator or {})
    params = {}
    for k, v in kwargs.items():
        if k in t.integrator:
            integ[k] = v
        else:
            params[k] = v
    for k in integ:
        if k not in t.integrator:
            raise FpegInputError("unknown integrator setting '%s' (settings: %s)"
                                 % (k, ", ".join(t.integrator)))
    vals = list(t.integrator_defaults)
    for k, v in integ.items():
        vals[t.integrator.index(k)] = float(v)
    return params, (ctypes.c_double * len(vals))(*vals)


def _result(model, outputs, status):
    t = tables()
    L = _lib.lib()
    out = {"model": t.models[model], "status": t.statuses[status]}
    for i, name in enumerate(t.outputs):
        if L.fpeg_output_defined(model, i):
            out[name] = outputs[i]
    return out


def _case(model, integrator, params):
    """(model id, integrator array, parameter array) of one case."""
    t = tables()
    m = _model_id(model)
    pv, integ = _split(params, integrator)
    vals = list(t.param_defaults)
    for k, v in pv.items():
        pid, si = parse_param(k, v)
        vals[pid] = si
    return m, integ, (ctypes.c_double * len(vals))(*vals)


def _answer_buffers():
    """Room for one case's outputs, its status and a message."""
    return ((ctypes.c_double * len(tables().outputs))(), ctypes.c_int(),
            ctypes.create_string_buffer(ERRLEN))


def run(model="otto", integrator=None, **params):
    """One case, as `fpeg run --json` computes it.

    Keyword arguments are parameters (MODEL.md names: stroke="30 mm",
    mass=5.0, p_intake="1.6 bar"; a number is SI, a string may carry a unit)
    or integrator settings (steps_per_cycle=512, rtol=1e-10, ...; also as
    `integrator={...}`).  Returns a dict: "model", "status" ("ok",
    "collision", ...) and every output the model defines, SI floats (NaN
    where the case gives none)."""
    L = _lib.lib()
    m, integ, p = _case(model, integrator, params)
    outs, status, err = _answer_buffers()
    rc = L.fpeg_api_run(m, integ, p, 1, 1, outs, ctypes.byref(status), err, ERRLEN)
    if rc:
        _raise(rc, err)
    return _result(m, list(outs), status.value)


TRACE_COLUMNS = ("t", "x", "v", "p_l", "p_r")


def trace(model="otto", integrator=None, **params):
    """One case as fpeg.run, with its whole trajectory as `fpeg run --trace`
    records it: the dict of fpeg.run plus "trace", numpy arrays t, x, v,
    p_l, p_r (SI; pressures NaN for the linear model)."""
    import numpy as np

    L = _lib.lib()
    m, integ, p = _case(model, integrator, params)
    outs, status, err = _answer_buffers()
    n = ctypes.c_size_t()
    cap = 65536
    while True:
        rows = np.empty((cap, len(TRACE_COLUMNS)))
        rc = L.fpeg_api_trace(m, integ, p, rows.ctypes.data_as(_lib.c_double_p), cap,
                              ctypes.byref(n), outs, ctypes.byref(status), err,
                              ERRLEN)
        if rc:
            _raise(rc, err)
        if n.value <= cap:
            break
        cap = n.value  # the run is deterministic: again, with room for all
    out = _result(m, list(outs), status.value)
    out["trace"] = {c: rows[:n.value, j].copy() for j, c in enumerate(TRACE_COLUMNS)}
    return out


def check_params(**params):
    """Why a case would come back invalid (fpeg_params_resolve's message),
    or "" when it resolves."""
    _, _, p = _case("otto", None, params)
    err = ctypes.create_string_buffer(ERRLEN)
    _lib.lib().fpeg_api_params_check(p, err, ERRLEN)
    return _lib.text(err.value)


def run_batch(model="otto", threads=None, integrator=None, **params):
    """Many cases at once through the lane engine and OpenMP threads
    (fpeg_run_batch).  Each parameter is a number, a string with a unit, or
    a numpy array (SI); arrays are broadcast against each other.  Returns a
    dict of numpy arrays of the broadcast shape: "status" (int8 codes,
    names in fpeg.STATUSES) and every output the model defines (SI).
    Results equal fpeg.run case by case, for any thread count."""
    import numpy as np

    t = tables()
    L = _lib.lib()
    m = _model_id(model)
    pv, integ = _split(params, integrator)
    cols = {}
    for k, v in pv.items():
        if isinstance(v, str):
            pid, si = parse_param(k, v)
            cols[pid] = np.float64(si)
        else:
            pid, _ = parse_param(k, 0.0) if np.ndim(v) else parse_param(k, v)
            cols[pid] = np.asarray(v, dtype=np.float64)
    shape = np.broadcast_shapes(*[np.shape(c) for c in cols.values()]) if cols else ()
    n = int(np.prod(shape)) if shape else 1
    table = np.empty((n, len(t.params)), dtype=np.float64)
    table[:] = np.asarray(t.param_defaults)
    for pid, c in cols.items():
        table[:, pid] = np.broadcast_to(c, shape).reshape(n)
    outs = np.empty((n, len(t.outputs)), dtype=np.float64)
    status = np.empty(n, dtype=np.intc)
    err = ctypes.create_string_buffer(ERRLEN)
    dp = _lib.c_double_p
    rc = L.fpeg_api_run(m, integ, table.ctypes.data_as(dp), n,
                        0 if threads is None else int(threads),
                        outs.ctypes.data_as(dp), status.ctypes.data_as(_lib.c_int_p),
                        err, ERRLEN)
    if rc:
        _raise(rc, err)
    res = {"status": status.astype(np.int8).reshape(shape)}
    for i, name in enumerate(t.outputs):
        if L.fpeg_output_defined(m, i):
            res[name] = outs[:, i].reshape(shape).copy()
    return res


def _spec_args(spec):
    """(path, text) for the C side: a path, or a dict rendered as JSON (which
    is YAML)."""
    if isinstance(spec, dict):
        return None, json.dumps(spec)
    if isinstance(spec, (str, os.PathLike)):
        return os.fspath(spec), None
    raise TypeError("spec must be a path or a dict, not %s" % type(spec).__name__)


def _enc(s):
    return s.encode() if s is not None else None


def _open_dataset(path):
    import xarray as xr
    last = None
    for engine in ("h5netcdf", "netcdf4"):
        try:
            with xr.open_dataset(path, engine=engine) as ds:
                return ds.load()
        except (ImportError, ValueError) as exc:
            last = exc
    raise last


def sweep(spec, output=None, threads=None):
    """Runs a sweep spec (a YAML path, or the same as a dict) as `fpeg sweep`
    does and returns the map as an xarray.Dataset, loaded into memory.
    With `output` the HDF5 file is kept there (else the spec's `output:` is
    ignored and a temporary file is removed)."""
    path, text = _spec_args(spec)
    L = _lib.lib()
    tmpdir = None
    if output is None:
        tmpdir = tempfile.mkdtemp(prefix="fpeg-sweep-")
        target = os.path.join(tmpdir, "sweep.h5")
    else:
        target = os.fspath(output)
    try:
        err = ctypes.create_string_buffer(ERRLEN)
        n = ctypes.c_size_t()
        rc = L.fpeg_api_sweep(_enc(path), _enc(text), target.encode(),
                              0 if threads is None else int(threads),
                              ctypes.byref(n), err, ERRLEN)
        if rc:
            _raise(rc, err)
        return _open_dataset(target)
    finally:
        if tmpdir:
            shutil.rmtree(tmpdir, ignore_errors=True)


def _num(v):
    return v if v == v and abs(v) != float("inf") else None  # JSON: NaN -> null


def _opt_outputs(r, which):
    t = tables()
    L = _lib.lib()
    outs = (ctypes.c_double * len(t.outputs))()
    status = ctypes.c_int()
    L.fpeg_api_opt_outputs(r, which, outs, ctypes.byref(status))
    model = int(L.fpeg_api_opt_number(r, b"model"))
    d = _result(model, [_num(v) for v in outs], status.value)
    return d


def _opt_dict(r, output):
    t = tables()
    L = _lib.lib()
    num = lambda k: L.fpeg_api_opt_number(r, k.encode())  # noqa: E731
    txt = lambda k: _lib.text(L.fpeg_api_opt_text(r, k.encode()))  # noqa: E731
    out = {"objective": t.outputs[int(num("objective"))],
           "sense": "maximize" if num("sense") > 0 else "minimize",
           "algorithm": txt("algorithm"),
           "plan": txt("plan"),
           "feasible": bool(num("found"))}
    if out["feasible"]:
        best = {}
        for j in range(int(num("nvars"))):
            x = ctypes.c_double()
            pid = L.fpeg_api_opt_var(r, j, ctypes.byref(x))
            best[t.params[pid]] = _num(x.value)
        out["best"] = best
        outputs = _opt_outputs(r, 0)
        out["objective_value"] = outputs[out["objective"]]
        out["outputs"] = outputs
        out["refined"] = _opt_outputs(r, 1)
        out["steps_per_cycle"] = int(num("steps_per_cycle"))
        out["refined_steps_per_cycle"] = int(num("refined_steps_per_cycle"))
        out["refine_rel"] = _num(num("refine_rel"))
        active = []
        for j in range(int(num("ncons"))):
            a = ctypes.c_int()
            oid = L.fpeg_api_opt_constraint(r, j, ctypes.byref(a))
            if a.value:
                active.append(t.outputs[oid])
        out["active_constraints"] = active
        out["start"] = int(num("best_start"))
        out["eval"] = int(num("best_eval"))
    else:
        out.update(best=None, outputs=None, refined=None, active_constraints=[],
                   failure=txt("failure"))
    out["evaluations"] = int(num("evaluations"))
    out["starts"] = int(num("starts"))
    out["stop_reason"] = txt("stop_reason")
    out["wall_s"] = _num(num("wall_s"))
    out["output"] = output
    return out


def _opt_history(r):
    import numpy as np
    L = _lib.lib()
    t = tables()
    n = int(L.fpeg_api_opt_number(r, b"evaluations"))
    nv = int(L.fpeg_api_opt_number(r, b"nvars"))
    start, index = np.empty(n, np.intc), np.empty(n, np.intc)
    feas, status = np.empty(n, np.intc), np.empty(n, np.intc)
    x, obj = np.empty((n, nv)), np.empty(n)
    ip, dp = _lib.c_int_p, _lib.c_double_p
    L.fpeg_api_opt_evals(r, start.ctypes.data_as(ip), index.ctypes.data_as(ip),
                         x.ctypes.data_as(dp), obj.ctypes.data_as(dp),
                         feas.ctypes.data_as(ip), status.ctypes.data_as(ip))
    hist = {"start": start, "eval_index": index, "objective": obj,
            "feasible": feas.astype(bool), "status": status.astype(np.int8)}
    for j in range(nv):
        hist[t.params[L.fpeg_api_opt_var(r, j, None)]] = x[:, j].copy()
    return hist


def optimize(spec, output=None, threads=None, history=False):
    """Runs an optimize spec (a YAML path or a dict) as `fpeg optimize` does
    and returns what `fpeg optimize --json` prints, as a dict with the same
    keys (NaN as None).  With `output` every evaluation is also written there
    (the HDF5 file `fpeg-plot opt` reads); "output" is that path or None.
    history=True adds "history": numpy arrays of every evaluation (start,
    eval_index, the variables, objective, feasible, status)."""
    path, text = _spec_args(spec)
    L = _lib.lib()
    r = ctypes.c_void_p()
    err = ctypes.create_string_buffer(ERRLEN)
    out_path = os.fspath(output) if output is not None else None
    rc = L.fpeg_api_optimize(_enc(path), _enc(text), _enc(out_path),
                             0 if threads is None else int(threads),
                             ctypes.byref(r), err, ERRLEN)
    if rc:
        _raise(rc, err)
    try:
        out = _opt_dict(r, out_path)
        if history:
            out["history"] = _opt_history(r)
        return out
    finally:
        L.fpeg_opt_result_destroy(r)
