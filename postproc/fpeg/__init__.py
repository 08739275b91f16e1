"""fpeg: the free-piston engine generator engine from Python.

    import fpeg
    fpeg.run(model="otto", stroke="30 mm", eta_comb=0.5)   # -> dict
    fpeg.trace(model="otto", eta_comb=0.5)["trace"]["x"]  # the trajectory
    fpeg.run_batch(model="otto", mass=numpy.linspace(3, 8, 50))
    ds = fpeg.sweep("sweeps/fig3.yaml")                  # -> xarray.Dataset
    fpeg.optimize("sweeps/optimize_prototype.yaml")      # -> dict

A thin layer over libfpeg.so (ctypes; the flat API of include/fpeg/api.h).
The library is found through $FPEG_LIBRARY, beside the package, in an
installed prefix's lib directory, or in the source tree's build/.  numpy is
needed by run_batch, xarray by sweep; run and optimize need neither."""

from .core import (check_params, optimize, parse_param, run, run_batch, sweep, tables,
                   trace)
from .errors import (FpegBusyError, FpegError, FpegFileError, FpegInputError,
                     FpegNotFound)
from ._lib import LibraryNotFound

__version__ = "0.1.0"

__all__ = ["run", "trace", "run_batch", "sweep", "optimize", "check_params", "parse_param",
           "tables", "library_path", "version", "FpegError", "FpegInputError",
           "FpegFileError", "FpegBusyError", "FpegNotFound", "LibraryNotFound",
           "PARAMETERS", "OUTPUTS", "MODELS", "STATUSES"]


def library_path():
    """The path of the libfpeg.so in use (loading it if needed)."""
    from . import _lib
    _lib.lib()
    return _lib.PATH


def version():
    """libfpeg's version and git description, e.g. '0.1.0 (v0.1-12-gabc)'."""
    from . import _lib
    L = _lib.lib()
    return "%s (%s)" % (_lib.text(L.fpeg_version()), _lib.text(L.fpeg_git_describe()))


def __getattr__(name):
    # The tables come from the library, loaded on first use.
    t = {"PARAMETERS": "params", "OUTPUTS": "outputs", "MODELS": "models",
         "STATUSES": "statuses"}.get(name)
    if t is None:
        raise AttributeError("module 'fpeg' has no attribute '%s'" % name)
    return list(getattr(tables(), t))
