"""Finding and binding libfpeg.so through ctypes.

Every prototype of the flat API (include/fpeg/api.h) is declared here, so
the rest of the package calls typed functions.  No struct layout is assumed:
parameters, integrator settings and outputs travel as arrays of doubles whose
lengths and names the library reports at run time."""

import ctypes
import ctypes.util
import glob
import os

ENV_VAR = "FPEG_LIBRARY"
_HERE = os.path.dirname(os.path.abspath(__file__))

c_double_p = ctypes.POINTER(ctypes.c_double)
c_int_p = ctypes.POINTER(ctypes.c_int)
c_size_p = ctypes.POINTER(ctypes.c_size_t)


class LibraryNotFound(ImportError):
    """libfpeg.so is not where the package looks; the message lists where."""


def candidates():
    """Paths to try, in order: beside the package (a copy installed with
    it), the lib directory of an installed prefix when the package sits in
    PREFIX/lib/pythonX.Y/{site,dist}-packages/fpeg, and the source tree's
    build/ when it runs from postproc/fpeg."""
    out = sorted(glob.glob(os.path.join(_HERE, "libfpeg.so*")))
    packages = os.path.dirname(_HERE)
    pyver = os.path.dirname(packages)
    libdirs = []
    if os.path.basename(packages) in ("site-packages", "dist-packages") and \
            os.path.basename(pyver).startswith("python"):
        libdirs.append(os.path.dirname(pyver))  # PREFIX/lib/python3.11/...
    tail = os.path.normpath(_HERE).split(os.sep)[-4:]
    if tail[:3] == ["share", "fpeg", "postproc"]:  # CMake's install of postproc/
        prefix = os.path.dirname(os.path.dirname(os.path.dirname(packages)))
        libdirs += [os.path.join(prefix, "lib"), os.path.join(prefix, "lib64")]
    for libdir in libdirs:
        for sub in ("", "x86_64-linux-gnu", "aarch64-linux-gnu"):
            out += sorted(glob.glob(os.path.join(libdir, sub, "libfpeg.so*")))
    root = os.path.dirname(os.path.dirname(_HERE))  # postproc/fpeg -> the tree
    out.append(os.path.join(root, "build", "libfpeg.so"))
    return out


def _open():
    explicit = os.environ.get(ENV_VAR)
    if explicit:
        try:
            return ctypes.CDLL(explicit), explicit
        except OSError as exc:
            raise LibraryNotFound("%s=%s cannot be loaded: %s"
                                  % (ENV_VAR, explicit, exc)) from None
    tried = []
    for path in candidates():
        if not os.path.exists(path):
            tried.append(path)
            continue
        try:
            return ctypes.CDLL(path), path
        except OSError as exc:
            tried.append("%s (%s)" % (path, exc))
    system = ctypes.util.find_library("fpeg")
    for name in ([system] if system else []) + ["libfpeg.so.0", "libfpeg.so"]:
        try:
            return ctypes.CDLL(name), name
        except OSError:
            tried.append(name)
    raise LibraryNotFound(
        "cannot find libfpeg.so: set %s=/path/to/libfpeg.so, or build it "
        "(cmake --build build) in the source tree; looked at %s"
        % (ENV_VAR, ", ".join(tried) or "nothing"))


def _declare(lib):
    C = ctypes
    sig = {
        "fpeg_version": (C.c_char_p, []),
        "fpeg_git_describe": (C.c_char_p, []),
        "fpeg_err_name": (C.c_char_p, [C.c_int]),
        "fpeg_model_str": (C.c_char_p, [C.c_int]),
        "fpeg_model_find": (C.c_int, [C.c_char_p]),
        "fpeg_status_str": (C.c_char_p, [C.c_int]),
        "fpeg_output_defined": (C.c_int, [C.c_int, C.c_int]),
        "fpeg_api_param_count": (C.c_int, []),
        "fpeg_api_param_name": (C.c_char_p, [C.c_int]),
        "fpeg_api_param_unit": (C.c_char_p, [C.c_int]),
        "fpeg_api_output_count": (C.c_int, []),
        "fpeg_api_output_name": (C.c_char_p, [C.c_int]),
        "fpeg_api_output_unit": (C.c_char_p, [C.c_int]),
        "fpeg_api_output_long_name": (C.c_char_p, [C.c_int]),
        "fpeg_api_integrator_count": (C.c_int, []),
        "fpeg_api_integrator_name": (C.c_char_p, [C.c_int]),
        "fpeg_api_model_count": (C.c_int, []),
        "fpeg_api_status_count": (C.c_int, []),
        "fpeg_api_params_default": (None, [c_double_p]),
        "fpeg_api_integrator_default": (None, [c_double_p]),
        "fpeg_api_param_parse": (C.c_int, [C.c_char_p, C.c_char_p, c_int_p,
                                           c_double_p, C.c_char_p, C.c_size_t]),
        "fpeg_api_trace": (C.c_int, [C.c_int, c_double_p, c_double_p, c_double_p,
                                     C.c_size_t, c_size_p, c_double_p, c_int_p,
                                     C.c_char_p, C.c_size_t]),
        "fpeg_api_params_check": (None, [c_double_p, C.c_char_p, C.c_size_t]),
        "fpeg_api_run": (C.c_int, [C.c_int, c_double_p, c_double_p, C.c_size_t,
                                   C.c_int, c_double_p, c_int_p, C.c_char_p,
                                   C.c_size_t]),
        "fpeg_api_sweep": (C.c_int, [C.c_char_p, C.c_char_p, C.c_char_p, C.c_int,
                                     c_size_p, C.c_char_p, C.c_size_t]),
        "fpeg_api_optimize": (C.c_int, [C.c_char_p, C.c_char_p, C.c_char_p,
                                        C.c_int, C.POINTER(C.c_void_p),
                                        C.c_char_p, C.c_size_t]),
        "fpeg_opt_result_destroy": (None, [C.c_void_p]),
        "fpeg_api_opt_number": (C.c_double, [C.c_void_p, C.c_char_p]),
        "fpeg_api_opt_text": (C.c_char_p, [C.c_void_p, C.c_char_p]),
        "fpeg_api_opt_var": (C.c_int, [C.c_void_p, C.c_int, c_double_p]),
        "fpeg_api_opt_constraint": (C.c_int, [C.c_void_p, C.c_int, c_int_p]),
        "fpeg_api_opt_outputs": (C.c_int, [C.c_void_p, C.c_int, c_double_p,
                                           c_int_p]),
        "fpeg_api_opt_evals": (None, [C.c_void_p, c_int_p, c_int_p, c_double_p,
                                      c_double_p, c_int_p, c_int_p]),
    }
    for name, (res, args) in sig.items():
        fn = getattr(lib, name)
        fn.restype = res
        fn.argtypes = args
    return lib


_LIB = None
PATH = None


def lib():
    """The loaded library (loaded on first use)."""
    global _LIB, PATH
    if _LIB is None:
        handle, PATH = _open()
        _LIB = _declare(handle)
    return _LIB


def text(b):
    return b.decode("utf-8", "replace") if b is not None else None
