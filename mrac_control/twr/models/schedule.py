"""Piecewise-constant changes of robot A in time (a changing robot).

The ground effects of `RobotOptions` -- wheel slip ``slip`` =
(kappa_u, kappa_r), the wheel-radius error ``radius_error`` = (rho_R,
rho_L) (true radius over nominal, per wheel) and a heading-rate bias
``heading_bias`` (rad/s) -- hold from t = 0 and may change at given
times: ``schedule=((10.0, {'slip': 0.5}), (20.0, {'heading_bias':
0.05}))`` steps to a wet floor at 10 s and adds a drift at 20 s. Each
change sets the named effects from its time on; the others keep their
values. Deterministic: the robot's kernel reads the active segment of a
table in its parameter vector.

From the body velocities (u, r) the robot's inner loop delivers, the
ground sees

.. math::

    \\omega_{R,L} = (u \\pm b r / 2) / R, \\quad
    u_g = \\tfrac{R}{2}(\\rho_R \\omega_R + \\rho_L \\omega_L), \\quad
    r_g = \\tfrac{R}{b}(\\rho_R \\omega_R - \\rho_L \\omega_L), \\\\
    \\dot x = \\kappa_u u_g \\cos\\psi, \\quad
    \\dot y = \\kappa_u u_g \\sin\\psi, \\quad
    \\dot\\psi = \\kappa_r r_g + \\beta.
"""

import numbers

import numpy as np

from ...kernel.jit import jitable
from ..._validation import as_positive_pair, as_positive_scalar
from .wheels import body_pair, wheel_pair

__all__ = ["SCHEDULED", "check_schedule", "schedule_table",
           "ground_velocities", "SEGMENT"]

#: Effects a schedule may change.
SCHEDULED = ("slip", "radius_error", "heading_bias")
#: Numbers per segment (row) of the table: t_start, kappa_u, kappa_r,
#: rho_R, rho_L, heading bias.
SEGMENT = 6


def check_effect(key, value, name):
    """Return one effect normalised: a pair of floats or a float."""
    if key == "heading_bias":
        if isinstance(value, bool) or not isinstance(value, numbers.Real) \
                or not np.isfinite(value):
            raise ValueError(f"{name}: expected a finite number, got "
                             f"{value!r}")
        return float(value)
    return tuple(float(v) for v in as_positive_pair(value, name))


def check_schedule(schedule):
    """Check a schedule; return it as a tuple of (time, dict).

    Parameters
    ----------
    schedule : sequence of (float, dict)
        Changes in strictly increasing time order, each time > 0, each
        dict mapping names of `SCHEDULED` to new values.

    Returns
    -------
    tuple of (float, tuple)
        The times as floats, each change as sorted ``(name, value)``
        pairs (hashable, so that `RobotOptions` stays hashable).

    Raises
    ------
    ValueError, TypeError
        Naming ``schedule`` (with the entry's index) when an entry is not
        a (time, dict) pair, a time is not > 0 or not after the previous
        one, or a key or value is invalid.
    """
    if schedule is None:
        return ()
    if isinstance(schedule, (str, dict)) or not hasattr(schedule, "__len__"):
        raise TypeError(f"schedule: expected a sequence of (time, dict) "
                        f"pairs, got {type(schedule).__name__}")
    out, last = [], 0.0
    for i, entry in enumerate(schedule):
        label = f"schedule[{i}]"
        changes = _changes(entry, label)
        t = as_positive_scalar(entry[0], label)
        if t <= last:
            raise ValueError(f"{label}: times must increase strictly and "
                             f"be > 0; got {t:g} after {last:g}")
        unknown = sorted(set(changes) - set(SCHEDULED))
        if unknown or not changes:
            raise ValueError(f"{label}: expected changes of {SCHEDULED}, "
                             f"got {sorted(changes)}")
        checked = {key: check_effect(key, value, f"{label}[{key!r}]")
                   for key, value in changes.items()}
        out.append((t, tuple(sorted(checked.items()))))
        last = t
    return tuple(out)


def _changes(entry, label):
    """Return the changes of a (time, dict) entry as a dict."""
    try:
        if not (isinstance(entry, (tuple, list)) and len(entry) == 2):
            raise TypeError
        return dict(entry[1])  # also the checked form, pairs (key, value)
    except (TypeError, ValueError):
        raise TypeError(f"{label}: expected a (time, dict) pair, got "
                        f"{entry!r}") from None


def schedule_table(slip, radius_error, heading_bias, schedule):
    """Return the segment table read by `ground_velocities`.

    Returns
    -------
    ndarray, (count, SEGMENT)
        One row per segment, the first starting at t = 0 with the
        options' own values.
    """
    state = {"slip": tuple(slip), "radius_error": tuple(radius_error),
             "heading_bias": float(heading_bias)}
    rows = [(0.0, dict(state))]
    for t, changes in schedule:
        state.update(dict(changes))
        rows.append((t, dict(state)))
    return np.array([[t, *s["slip"], *s["radius_error"], s["heading_bias"]]
                     for t, s in rows], dtype=float)


@jitable
def ground_velocities(t, u, r, table, R, b):
    """Return the ground's (u, r) at time t from the inner loop's (u, r).

    `table` is the `schedule_table`, (count, SEGMENT).
    """
    count = table.shape[0]
    seg = 0
    for k in range(1, count):
        if t >= table[k, 0]:
            seg = k
    rho_R = table[seg, 3]
    rho_L = table[seg, 4]
    if rho_R != 1.0 or rho_L != 1.0:
        w_R, w_L = wheel_pair(u, r, R, b)
        u, r = body_pair(rho_R * w_R, rho_L * w_L, R, b)
    return table[seg, 1] * u, table[seg, 2] * r + table[seg, 5]
