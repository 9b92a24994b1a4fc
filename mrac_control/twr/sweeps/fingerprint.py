"""What a sweep's checkpoint belongs to: its fingerprint.

`sweep_fingerprint` describes a sweep or a Monte Carlo by what
determines its rows: the runs (every run's parameters, as a digest, and
the grid or the sampler and its seed, readable), the base scenario, the
horizon, the controller, the tolerances, the settling band, the
divergence bounds and step budget, and the package's version. The
checkpoint (`mrac_control.engine.checkpoint.run_chunks`) refuses a file
written with another fingerprint, naming each key that differs.

Objects are described by their ``repr`` with every array entry in full
(memory addresses removed), so that two equal scenarios give the same
text in any session.
"""

import hashlib
import json
import re
import sys

import numpy as np

from ..._package import package_version
from .variants import cell_value

__all__ = ["sweep_fingerprint", "digest"]

_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")


def _text(obj):
    with np.printoptions(threshold=sys.maxsize, floatmode="unique"):
        return _ADDRESS.sub("", repr(obj))


def digest(obj):
    """A short hash of `obj`'s full ``repr`` (12 hex digits)."""
    return hashlib.sha256(_text(obj).encode()).hexdigest()[:12]


def _controller(ctl):
    """A name, or a system's name with a digest of its labels and params."""
    if isinstance(ctl, str):
        return ctl
    labels = [getattr(ctl, key, None) for key in
              ("input_labels", "output_labels", "state_labels")]
    return (f"{type(ctl).__name__} {getattr(ctl, 'name', '?')!r} "
            f"{digest([labels, getattr(ctl, 'params', None), str(ctl)])}")


def _row_text(row):
    return {key: (_controller(value) if key == "controller"
                  else cell_value(value)) for key, value in row.items()}


def _number(value):
    return value if isinstance(value, str) else float(value)


def sweep_fingerprint(kind, rows, base, controller, horizon, band, rtol,
                      atol, gain_bound, max_steps, sampler, bounds=None):
    """The fingerprint of a sweep's checkpoint (a dict of JSON values).

    Parameters
    ----------
    kind : {'sweep', 'monte_carlo'}
        Which function runs the rows.
    rows : list of dict
        Parameters of every run (as given to `scenario_variant`, and
        ``controller``).
    base : Scenario
        The base scenario.
    controller : str or IO system
        Controller of the rows without one.
    horizon, band, rtol, atol, gain_bound, max_steps
        The checked horizon (s), settling band and options.
    sampler : dict
        The grid or the sampler, readable: ``{'grid': ...}`` or
        ``{'n': ..., 'seed': ..., 'ranges': ...}``.
    bounds : dict, optional
        The guards' further bounds by signal label
        (`mrac_control.Guards.bounds`); they stop runs, so they change
        rows.
    """
    fingerprint = {"kind": kind, **sampler,
                   "runs": f"{len(rows)} runs, digest "
                           f"{digest([_row_text(r) for r in rows])}",
                   "base": f"{base.name!r}, digest {digest(base)}",
                   "controller": _controller(controller),
                   "horizon": float(horizon), "band": float(band),
                   "rtol": float(rtol), "atol": float(atol),
                   "gain_bound": _number(gain_bound),
                   "max_steps": _number(max_steps),
                   "bounds": {str(label): float(limit) for label, limit
                              in sorted((bounds or {}).items())},
                   "version": package_version()}
    return json.loads(json.dumps(fingerprint, default=str))


def grid_description(grid):
    """A dict grid as its names and value lists, a list grid by size."""
    if isinstance(grid, dict):
        return {name: [cell_value(v) for v in values] if len(values) <= 8
                else f"{len(values)} values, digest {digest(list(values))}"
                for name, values in grid.items()}
    return f"{len(grid)} rows"


def seed_description(seed):
    """An integer seed as itself; a Generator or None by its kind."""
    if seed is None:
        return "None (fresh entropy: a run cannot be resumed)"
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        return int(seed)
    return f"{type(seed).__name__}"
