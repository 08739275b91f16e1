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


def main(argv=None):
    """Runs one command; returns the exit status (0 ok, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args) or 0
    except PlotError as exc:
        sys.stdout.flush()
        sys.stderr.write("fpeg-plot: %s: %s\n" % (args.command, exc))
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # a bug, or a file broken in a way we did not foresee
        if os.environ.get("FPEG_PLOT_DEBUG"):
            raise
        sys.stdout.flush()
        sys.stderr.write("fpeg-plot: %s: internal error: %s: %s (set "
                         "FPEG_PLOT_DEBUG=1 for a traceback)\n"
                         % (args.command, type(exc).__name__,
                            " ".join(str(exc).split())))
        return 1
