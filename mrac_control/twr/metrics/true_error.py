"""Tracking error of the true (not the measured) robot posture."""

import numpy as np

from ..._validation import as_positive_scalar
from .signals import signal

__all__ = ["true_position_error", "tracking_error_stats"]


def _true(response, coord):
    try:
        return signal(response, f"{coord}_a_true")
    except ValueError:
        return signal(response, f"{coord}_a")


def true_position_error(response):
    """Return the distance between the true robot A and robot B.

    .. math::

        d(t) = \\sqrt{(x_b - x_a^{true})^2 + (y_b - y_a^{true})^2}

    With measurement noise the loop's ``x_e, y_e`` (and so
    `position_error`) contain the noise; this is the error on the ground.
    Responses of the kinematic robot (no ``x_a_true`` output) give the
    distance of ``x_a, y_a``.

    Parameters
    ----------
    response : control.TimeResponseData
        A response of `mrac_control.twr.simulate`.

    Returns
    -------
    ndarray
        The distance d at every time point (m).
    """
    return np.hypot(signal(response, "x_b") - _true(response, "x"),
                    signal(response, "y_b") - _true(response, "y"))


def tracking_error_stats(response, after=0.0):
    """Summarise the true position error from a time on.

    Parameters
    ----------
    response : control.TimeResponseData
        A response of `mrac_control.twr.simulate`.
    after : float, optional
        Start (s) of the window, >= 0, e.g. the end of the initial
        transient. Default 0.

    Returns
    -------
    dict
        ``max``, ``rms`` and ``final`` of `true_position_error` on
        ``t >= after`` (m), and ``after``.

    Raises
    ------
    ValueError
        If no time point lies at or after `after`.
    """
    after = as_positive_scalar(after, "after", allow_zero=True)
    time = np.asarray(response.time)
    sel = time >= after
    if not np.any(sel):
        raise ValueError(f"after: no time point at or after {after} s; the "
                         f"response ends at {time[-1]} s")
    d = true_position_error(response)[sel]
    return {"after": after, "max": float(d.max()),
            "rms": float(np.sqrt(np.mean(d ** 2))), "final": float(d[-1])}
