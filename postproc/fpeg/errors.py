"""Exceptions carrying libfpeg's messages.  One class per kind of failure in
the library's result-code space (include/fpeg/error.h)."""


class FpegError(Exception):
    """A call into libfpeg failed.  `code` is the library's result code
    (negative), `code_name` its name (FPEG_EINVAL, ...); str() is the
    library's message, naming what the caller wrote."""

    def __init__(self, message, code=None, code_name=None):
        super().__init__(message)
        self.code = code
        self.code_name = code_name


class FpegInputError(FpegError, ValueError):
    """Invalid input (FPEG_EINVAL): an unknown parameter, a bad unit, a spec
    error "FILE:LINE:COLUMN: ..."."""


class FpegFileError(FpegError, OSError):
    """A system or HDF5 call failed, or a file is damaged (FPEG_EIO,
    FPEG_EBADFILE)."""

    def __str__(self):
        return self.args[0] if self.args else ""


class FpegBusyError(FpegError):
    """The output's journal is held by another process (FPEG_EBUSY)."""


class FpegNotFound(FpegError):
    """Nothing feasible, or nothing to do (FPEG_ENOTFOUND)."""


_BY_NAME = {
    "FPEG_EINVAL": FpegInputError,
    "FPEG_EIO": FpegFileError,
    "FPEG_EBADFILE": FpegFileError,
    "FPEG_EBUSY": FpegBusyError,
    "FPEG_ENOTFOUND": FpegNotFound,
}


def from_code(code, code_name, message):
    cls = _BY_NAME.get(code_name, FpegError)
    return cls(message or code_name, code, code_name)
