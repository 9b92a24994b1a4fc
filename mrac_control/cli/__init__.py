"""Command-line interface ``mrac-twr`` (also ``python -m mrac_control``).

Each subcommand lives in its own module, which provides ``HELP`` (its
line in ``--help``), ``add_parser(subparsers)`` and ``run(args)``;
``_SUBCOMMANDS`` lists them. The arguments are parsed before anything
heavy is imported: `main` adds only the chosen subcommand's options, a
subcommand module imports the simulation (python-control, numba, ...)
only in ``run``; the choices of its options are the static copies of
the registries' names in `mrac_control.cli.names`. ``mrac-twr --help``
and an argument error of any subcommand return at once. A library error
is printed in the command line's words (`mrac_control.cli.errors`: the
flags, not the Python keywords).
"""

import argparse
import importlib
import sys

from .errors import flag_message, flags_of

__all__ = ["main", "build_parser"]

#: Subcommand modules, in the order ``--help`` lists them.
_SUBCOMMANDS = ("paper", "compare", "sweep", "bullet", "physics")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit code 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _module(name):
    return importlib.import_module(f"{__name__}.{name}")


def build_parser(commands=None):
    """Return the argument parser of ``mrac-twr``.

    Parameters
    ----------
    commands : str or list of str, optional
        The subcommand(s) whose options the parser knows (default all);
        the others are listed with their one-line help only; `main` asks
        for the chosen one alone.

    Returns
    -------
    argparse.ArgumentParser
        One subcommand per module of ``_SUBCOMMANDS``; its errors are one
        line and exit with code 2.

    Raises
    ------
    ValueError
        If `commands` names an unknown subcommand.
    """
    commands = (_SUBCOMMANDS if commands is None else (commands,)
                if isinstance(commands, str) else tuple(commands))
    unknown = [name for name in commands if name not in _SUBCOMMANDS]
    if unknown:
        raise ValueError(f"commands: unknown subcommand(s) {unknown}; "
                         f"choose from {list(_SUBCOMMANDS)}")
    parser = _Parser(prog="mrac-twr",
                     description="MRAC trajectory tracking of a two-wheeled "
                                 "robot (python-control).")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND",
                                       parser_class=_Parser)
    subparsers.required = True
    for name in _SUBCOMMANDS:
        module = _module(name)
        if name in commands:
            sub = module.add_parser(subparsers)
            sub.set_defaults(run=module.run, flags=flags_of(sub))
        else:
            subparsers.add_parser(name, help=module.HELP)
    return parser


def _command(argv):
    """The subcommand `argv` asks for (its first non-option), or None."""
    first = next((arg for arg in argv if not arg.startswith("-")), None)
    return first if first in _SUBCOMMANDS else None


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
    argv = sys.argv[1:] if argv is None else list(argv)
    command = _command(argv)
    parser = build_parser(() if command is None else (command,))
    args = parser.parse_args(argv)
    from ..sim.guards import DivergenceError

    try:
        return args.run(args) or 0
    except (ValueError, TypeError) as exc:
        print(f"mrac-twr {args.command}: error: "
              f"{flag_message(exc, args.flags)}", file=sys.stderr)
        return 2
    except DivergenceError as exc:
        print(f"mrac-twr {args.command}: error: {exc}", file=sys.stderr)
        return 1
