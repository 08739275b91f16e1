"""fpeg-plot's command line: parse, dispatch, turn bad input into a one-line
message and exit status 2."""

import argparse
import os
import sys

from .errors import PlotError

COMMANDS = ("map", "trace", "phase", "opt", "summary")

DESCRIPTION = """\
Plots and summaries of fpeg's output files.  Values are SI in the files and
shown in the units engineers read (bar, mm, Hz, kW, %)."""

EPILOG = """\
map, trace and phase draw the paper's Figs. 3, 4 and 5.
Run 'fpeg-plot COMMAND --help' for each command's options."""


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors in fpeg-plot's one-line form (exit 2)."""

    def error(self, message):
        self.print_usage(sys.stderr)
        self.exit(2, "%s: %s\n" % (self.prog, message))


def build_parser():
    from . import map as map_cmd, opt, phase, summary, trace

    parser = _Parser(prog="fpeg-plot", description=DESCRIPTION, epilog=EPILOG,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    from . import __version__
    parser.add_argument("--version", action="version",
                        version="fpeg-plot %s" % __version__)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND",
                                parser_class=_Parser)
    sub.required = True
    for module in (map_cmd, trace, phase, opt, summary):
        module.add_parser(sub)
    return parser


# Debian packages the tool needs; a Python that lacks one of them is the
# wrong interpreter, not a bug.
NEEDED = {"numpy": "python3-numpy", "matplotlib": "python3-matplotlib",
          "h5py": "python3-h5py", "xarray": "python3-xarray",
          "h5netcdf": "python3-h5netcdf", "netCDF4": "python3-netcdf4",
          "yaml": "python3-yaml"}
DEBIAN_PYTHON = "/usr/bin/python3"


def missing_module_message(exc, executable=None, script=None):
    """The one-line message for a ModuleNotFoundError of a needed package,
    naming the interpreter to use instead; None for any other module."""
    name = (getattr(exc, "name", None) or "").split(".")[0]
    if name not in NEEDED:
        return None
    executable = executable or sys.executable or "this python"
    script = script or os.path.join(os.path.dirname(os.path.dirname(
        os.path.abspath(__file__))), "fpeg-plot")
    if os.path.realpath(executable) != os.path.realpath(DEBIAN_PYTHON) and \
            os.path.exists(DEBIAN_PYTHON):
        hint = "run it with %s (%s %s ...)" % (DEBIAN_PYTHON, DEBIAN_PYTHON, script)
    else:
        hint = "install Debian's %s (apt-get install %s)" % (NEEDED[name], NEEDED[name])
    return ("fpeg-plot: %s cannot import %s (Debian's %s); %s"
            % (executable, name, NEEDED[name], hint))


def _quiet_broken_pipe():
    """The reader of stdout went away (`fpeg-plot summary F | head -1`):
    stop quietly, as cat or ls do.  Later writes (the interpreter's final
    flush) go to /dev/null."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 128 + 13  # the status of a program killed by SIGPIPE


def main(argv=None):
    """Runs one command; returns the exit status (0 ok, 2 bad input, 1 a
    bug or a missing package, 141 when stdout's reader went away)."""
    try:
        return _main(argv)
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except ModuleNotFoundError as exc:
        msg = missing_module_message(exc)
        if msg is None:
            raise
        sys.stderr.write(msg + "\n")
        return 1


def _main(argv):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        rc = args.run(args) or 0
        sys.stdout.flush()  # inside the try: a closed pipe shows here
        return rc
    except PlotError as exc:
        sys.stdout.flush()
        sys.stderr.write("fpeg-plot: %s: %s\n" % (args.command, exc))
        return 2
    except KeyboardInterrupt:
        return 130
    except (BrokenPipeError, ModuleNotFoundError):
        raise
    except Exception as exc:  # a bug, or a file broken in a way we did not foresee
        if os.environ.get("FPEG_PLOT_DEBUG"):
            raise
        sys.stdout.flush()
        sys.stderr.write("fpeg-plot: %s: internal error: %s: %s (set "
                         "FPEG_PLOT_DEBUG=1 for a traceback)\n"
                         % (args.command, type(exc).__name__,
                            " ".join(str(exc).split())))
        return 1
