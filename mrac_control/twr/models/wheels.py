"""Differential-drive wheel mapping and wheel-speed saturation.

A two-wheeled robot with wheel radius R and track width b (distance
between the wheels) turns its right and left wheel speeds
:math:`\\omega_R, \\omega_L` (rad/s) into the body velocities of the
unicycle model (paper eqs. 3-5):

.. math::

    u = \\frac{R}{2}(\\omega_R + \\omega_L), \\qquad
    r = \\frac{R}{b}(\\omega_R - \\omega_L)

and back, :math:`\\omega_{R,L} = (u \\pm b r / 2) / R`.
"""

import numpy as np

from ...kernel.jit import jitable
from ..._validation import as_positive_scalar

__all__ = ["wheel_speeds", "body_velocities", "saturate_wheel_speeds",
           "SATURATION_MODES", "saturated_pair", "wheel_pair", "body_pair"]

#: Ways of enforcing the wheel-speed limit, see `saturate_wheel_speeds`.
SATURATION_MODES = ("clip", "scale")


def wheel_speeds(u, r, wheel_radius, track_width):
    """Return the wheel speeds (w_R, w_L) for body velocities (u, r).

    .. math::

        \\omega_R = \\frac{u + b r / 2}{R}, \\qquad
        \\omega_L = \\frac{u - b r / 2}{R}

    Parameters
    ----------
    u, r : float or array_like
        Linear (m/s) and angular (rad/s) velocity.
    wheel_radius : float
        Wheel radius R (m), > 0.
    track_width : float
        Distance b between the wheels (m), > 0.

    Returns
    -------
    w_R : float or ndarray
        Right wheel speed (rad/s), shaped like `u` and `r`.
    w_L : float or ndarray
        Left wheel speed (rad/s).
    """
    R = as_positive_scalar(wheel_radius, "wheel_radius")
    b = as_positive_scalar(track_width, "track_width")
    return wheel_pair(u, r, R, b)


def body_velocities(w_R, w_L, wheel_radius, track_width):
    """Return the body velocities (u, r) for wheel speeds (w_R, w_L).

    .. math::

        u = \\frac{R}{2}(\\omega_R + \\omega_L), \\qquad
        r = \\frac{R}{b}(\\omega_R - \\omega_L)

    The inverse of `wheel_speeds`.

    Parameters
    ----------
    w_R, w_L : float or array_like
        Right and left wheel speeds (rad/s).
    wheel_radius : float
        Wheel radius R (m), > 0.
    track_width : float
        Distance b between the wheels (m), > 0.

    Returns
    -------
    u : float or ndarray
        Linear velocity (m/s), shaped like `w_R` and `w_L`.
    r : float or ndarray
        Angular velocity (rad/s).
    """
    R = as_positive_scalar(wheel_radius, "wheel_radius")
    b = as_positive_scalar(track_width, "track_width")
    return body_pair(w_R, w_L, R, b)


def saturate_wheel_speeds(w_R, w_L, max_wheel_speed, mode="clip"):
    """Limit the wheel speeds to ``|w| <= max_wheel_speed``.

    Parameters
    ----------
    w_R, w_L : float or array_like
        Commanded wheel speeds (rad/s).
    max_wheel_speed : float
        The limit (rad/s), > 0.
    mode : {'clip', 'scale'}, optional
        ``'clip'`` (default) limits each wheel on its own, as a motor
        driver does; the ratio of the wheel speeds, so the curvature r/u
        of the commanded arc, changes. ``'scale'`` divides both by the
        same factor :math:`\\max(1, \\max(|\\omega_R|, |\\omega_L|) /
        \\omega_{max})`, which keeps the curvature and slows the robot
        down along the commanded arc.

    Returns
    -------
    w_R : float or ndarray
        The limited right wheel speed.
    w_L : float or ndarray
        The limited left wheel speed.
    """
    limit = as_positive_scalar(max_wheel_speed, "max_wheel_speed")
    if mode not in SATURATION_MODES:
        raise ValueError(f"mode: expected one of {SATURATION_MODES}, got "
                         f"{mode!r}")
    return saturated_pair(np.asarray(w_R, dtype=float),
                          np.asarray(w_L, dtype=float), limit,
                          SATURATION_MODES.index(mode))


# Unchecked equations, shared with the robot block and the fast paths;
# numbers or arrays alike.

@jitable
def wheel_pair(u, r, R, b):
    """Return (w_R, w_L) for (u, r), unchecked (numbers or arrays)."""
    return (u + 0.5 * b * r) / R, (u - 0.5 * b * r) / R


@jitable
def body_pair(w_R, w_L, R, b):
    """Return (u, r) for (w_R, w_L), unchecked (numbers or arrays)."""
    return 0.5 * R * (w_R + w_L), R * (w_R - w_L) / b


@jitable
def saturated_pair(w_R, w_L, limit, mode):
    """Return the limited wheel speeds; mode 0 clips, 1 scales."""
    if mode == 0:
        return (np.minimum(np.maximum(w_R, -limit), limit),
                np.minimum(np.maximum(w_L, -limit), limit))
    factor = np.maximum(1.0, np.maximum(np.abs(w_R), np.abs(w_L)) / limit)
    return w_R / factor, w_L / factor
