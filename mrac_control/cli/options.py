"""Argument types shared by the subcommands."""

import argparse
import math
import os
import pathlib

__all__ = ["positive_float", "positive_int", "check_out_dir", "check_horizon",
           "SYSTEM_PATHS"]

#: Folders `--out` may not point into (device and kernel files).
SYSTEM_PATHS = ("/proc", "/sys", "/dev")


def positive_float(text):
    """Parse a finite number > 0 for argparse."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}")
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, "
                                         f"got {text!r}")
    return value


def positive_int(text):
    """Parse an integer > 0 for argparse."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def check_out_dir(text, option="--out"):
    """Return `text` as the folder of the figures, checked before any run.

    It must be an existing, writable directory, or a path whose nearest
    existing ancestor is a writable directory (it is created later); an
    existing file, or a path under `SYSTEM_PATHS`, is refused.

    Raises
    ------
    ValueError
        Naming `option`, in one line.
    """
    path = pathlib.Path(text).expanduser()
    resolved = path.resolve()
    for system in SYSTEM_PATHS:
        if resolved == pathlib.Path(system) or str(resolved).startswith(
                system + os.sep):
            raise ValueError(f"{option}: {text!r} is under the system folder "
                             f"{system}; choose a folder of your own")
    if path.exists():
        if not path.is_dir():
            raise ValueError(f"{option}: {text!r} exists and is not a "
                             f"directory; give a folder for the figures")
        if not os.access(path, os.W_OK | os.X_OK):
            raise ValueError(f"{option}: the directory {text!r} is not "
                             f"writable")
        return path
    parent = resolved.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"{option}: cannot create {text!r}: {str(parent)!r} "
                         f"is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"{option}: cannot create {text!r}: the directory "
                         f"{str(parent)!r} is not writable")
    return path


def check_horizon(horizon, spacing, option="--horizon"):
    """Refuse a horizon shorter than one output step `spacing`."""
    if horizon is not None and horizon < spacing:
        raise ValueError(f"{option}: {horizon:g} s is shorter than one "
                         f"output step ({spacing:g} s)")
