"""Command-line interface ``mrac-twr`` (also ``python -m mrac_control``).

Each subcommand lives in its own module, which provides
``add_parser(subparsers)`` and ``run(args)``; ``_SUBCOMMANDS`` lists them.
"""

import argparse
import sys

from ..sim.guards import DivergenceError
from . import bullet, compare, paper, sweep

__all__ = ["main", "build_parser"]

#: Subcommand modules, in the order ``--help`` lists them.
_SUBCOMMANDS = [paper, compare, sweep, bullet]


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit code 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser():
    """Return the argument parser of ``mrac-twr``.

    Returns
    -------
    argparse.ArgumentParser
        One subcommand per module of ``_SUBCOMMANDS``; its errors are one
        line and exit with code 2.
    """
    parser = _Parser(prog="mrac-twr",
                     description="MRAC trajectory tracking of a two-wheeled "
                                 "robot (python-control).")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND",
                                       parser_class=_Parser)
    subparsers.required = True
    for module in _SUBCOMMANDS:
        module.add_parser(subparsers).set_defaults(run=module.run)
    return parser


def main(argv=None):
    """Run ``mrac-twr`` with `argv` (default ``sys.argv[1:]``).

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name, e.g. ``['paper',
        '--json']``; default those of the command line.

    Returns
    -------
    int
        The exit code: 0 on success, 2 on bad arguments or input, 1
        when a simulation diverged (`mrac_control.sim.guards`).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args) or 0
    except (ValueError, TypeError) as exc:
        print(f"mrac-twr {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except DivergenceError as exc:
        print(f"mrac-twr {args.command}: error: {exc}", file=sys.stderr)
        return 1
