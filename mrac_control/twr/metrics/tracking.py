"""Performance metrics of a tracking response."""

import numpy as np
from scipy.integrate import trapezoid

from ..._validation import as_positive_scalar, as_vector
from ..models.posture import wrap_angle
from .signals import signal

__all__ = ["settling_time", "metrics_from_arrays", "tracking_metrics",
           "METRIC_NAMES"]

#: Keys of the dict returned by `metrics_from_arrays`, in order.
METRIC_NAMES = (
    "iae_position", "ise_position", "itae_position", "rms_position",
    "peak_position", "final_position", "settling_time", "iae_heading",
    "ise_heading", "itae_heading", "control_effort", "peak_u_a", "peak_r_a",
)


def settling_time(time, error, band=0.05):
    """Return the time after which ``|error|`` stays inside a band.

    Parameters
    ----------
    time : array_like
        Increasing time points.
    error : array_like
        Error at those times (same length).
    band : float, optional
        Half-width of the band, > 0. Default 0.05 (5 cm).

    Returns
    -------
    float or None
        The first time point from which every later sample has
        ``|error| < band``; 0 if the error starts inside and stays; None
        if the error is outside the band at the last sample (it never
        settles within the response).
    """
    time = as_vector(time, "time")
    error = as_vector(error, "error", time.size)
    band = as_positive_scalar(band, "band")
    outside = np.flatnonzero(np.abs(error) >= band)
    if outside.size == 0:
        return float(time[0])
    last = outside[-1]
    if last == time.size - 1:
        return None
    return float(time[last + 1])


def metrics_from_arrays(time, x_e, y_e, psi_e, u1, u2, u_a, r_a, band=0.05):
    """Return the tracking metrics of sampled signals as a dict.

    With the position error :math:`d = \\sqrt{x_e^2 + y_e^2}`, the
    heading error :math:`\\theta` = psi_e wrapped to (-pi, pi] and
    :math:`\\tau = t - t_0`, every integral is taken by the trapezoid
    rule (`scipy.integrate.trapezoid`) over the samples:

    .. math::

        \\mathrm{IAE} = \\int |d|\\,dt, \\quad
        \\mathrm{ISE} = \\int d^2\\,dt, \\quad
        \\mathrm{ITAE} = \\int \\tau |d|\\,dt, \\quad
        \\mathrm{RMS} = \\sqrt{\\mathrm{ISE} / (t_N - t_0)}, \\quad
        E_u = \\int (u_1^2 + u_2^2)\\,dt

    and likewise IAE, ISE, ITAE of the heading error; u = (u_1, u_2) is
    the controller output of eq. 19.

    Parameters
    ----------
    time : array_like
        Strictly increasing sample times, at least 2.
    x_e, y_e, psi_e : array_like
        Posture error (eq. 13) at those times.
    u1, u2 : array_like
        Controller outputs u_1 = u_b - u_a, u_2 = r_b - r_a.
    u_a, r_a : array_like
        Velocity commands of robot A.
    band : float, optional
        Half-width of the settling band of the position error, > 0.
        Default 0.05 (5 cm).

    Returns
    -------
    dict
        Keys `METRIC_NAMES`, values floats (units: m, s, rad):
        ``iae_position`` [m s], ``ise_position`` [m^2 s],
        ``itae_position`` [m s^2], ``rms_position`` [m],
        ``peak_position`` and ``final_position`` [m], ``settling_time``
        [s] (see `settling_time`; None if the error does not stay in
        the band), ``iae_heading`` [rad s], ``ise_heading`` [rad^2 s],
        ``itae_heading`` [rad s^2], ``control_effort`` (integral of
        u_1^2 + u_2^2), ``peak_u_a`` [m/s] and ``peak_r_a`` [rad/s]
        (largest absolute commands).

    Raises
    ------
    ValueError
        If the arrays differ in length, hold NaN or inf, or `time` is
        not strictly increasing.
    """
    time = as_vector(time, "time")
    if time.size < 2:
        raise ValueError(f"time: needs at least 2 samples, got {time.size}")
    if np.any(np.diff(time) <= 0):
        raise ValueError("time: must be strictly increasing")
    names = ("x_e", "y_e", "psi_e", "u1", "u2", "u_a", "r_a")
    values = (x_e, y_e, psi_e, u1, u2, u_a, r_a)
    x_e, y_e, psi_e, u1, u2, u_a, r_a = (
        as_vector(value, name, time.size)
        for name, value in zip(names, values))
    band = as_positive_scalar(band, "band")
    tau = time - time[0]
    dist = np.hypot(x_e, y_e)
    head = np.abs(wrap_angle(psi_e))
    ise = float(trapezoid(dist ** 2, time))
    return {
        "iae_position": float(trapezoid(dist, time)),
        "ise_position": ise,
        "itae_position": float(trapezoid(tau * dist, time)),
        "rms_position": float(np.sqrt(ise / tau[-1])),
        "peak_position": float(dist.max()),
        "final_position": float(dist[-1]),
        "settling_time": settling_time(time, dist, band),
        "iae_heading": float(trapezoid(head, time)),
        "ise_heading": float(trapezoid(head ** 2, time)),
        "itae_heading": float(trapezoid(tau * head, time)),
        "control_effort": float(trapezoid(u1 ** 2 + u2 ** 2, time)),
        "peak_u_a": float(np.abs(u_a).max()),
        "peak_r_a": float(np.abs(r_a).max()),
    }


def tracking_metrics(response, band=0.05):
    """Return the tracking metrics of a simulated response.

    Reads ``x_e, y_e, psi_e, u[0], u[1], u_a, r_a`` from the response
    and applies `metrics_from_arrays` (see there for the definitions).

    Parameters
    ----------
    response : control.TimeResponseData
        A response of `mrac_control.twr.simulate`.
    band : float, optional
        Settling band of the position error (default 0.05 m).

    Returns
    -------
    dict
        See `metrics_from_arrays`.

    Raises
    ------
    ValueError
        If the response lacks one of the signals.
    """
    names = ("x_e", "y_e", "psi_e", "u[0]", "u[1]", "u_a", "r_a")
    return metrics_from_arrays(response.time,
                               *(signal(response, name) for name in names),
                               band=band)
