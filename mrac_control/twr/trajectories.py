"""Earth-fixed reference trajectories and their flat outputs.

The unicycle (paper eqs. 6-8) is differentially flat with flat output the
position p(t) = (x(t), y(t)): a twice-differentiable path with non-zero
speed fixes the reference robot's inputs and heading,

.. math::

    u_b = \\sqrt{\\dot x^2 + \\dot y^2}, \\qquad
    \\psi_b = \\operatorname{atan2}(\\dot y, \\dot x), \\qquad
    r_b = \\frac{\\dot x \\ddot y - \\dot y \\ddot x}{\\dot x^2 + \\dot y^2}

This module makes such paths -- a straight line, a circle, a figure
eight and a spline through waypoints -- as `Trajectory` objects whose
`Trajectory.u_b` and `Trajectory.r_b` are the callables a `Scenario`
takes.
"""

import numbers

import numpy as np
from scipy.interpolate import CubicSpline

from .._validation import as_matrix, as_positive_scalar, as_vector

__all__ = ["Trajectory", "straight_line", "circle", "figure_eight",
           "waypoint_path", "MAX_YAW_RATE"]


class Trajectory:
    """A time-parametrised planar path and its flat outputs.

    Parameters
    ----------
    path : callable
        ``path(t, nu)`` returns the nu-th time derivative (nu = 0, 1, 2)
        of the position at the times `t` (a 1D array), shape
        ``(2, len(t))``.
    duration : float
        End time (s), > 0; the path starts at t = 0.
    periodic : bool, optional
        If True the path repeats with period `duration` and may be
        evaluated at any t >= 0; else only on [0, duration].
    name : str, optional
        Short name for tables and plots.
    waypoints : ndarray, optional
        The points the path was made from (kept for plots).

    Notes
    -----
    Headings from `heading` are wrapped to (-pi, pi]; the reference robot
    integrates :math:`r_b`, so its heading state is the continuous
    (unwrapped) one, equal to `heading` modulo 2 pi.
    """

    def __init__(self, path, duration, *, periodic=False, name="trajectory",
                 waypoints=None):
        if not callable(path):
            raise TypeError(f"path: expected a callable path(t, nu), got "
                            f"{type(path).__name__}")
        self._path = path
        self.duration = as_positive_scalar(duration, "duration")
        self.periodic = bool(periodic)
        self.name = str(name)
        self.waypoints = waypoints

    def __repr__(self):
        kind = "periodic, " if self.periodic else ""
        return (f"Trajectory({self.name!r}, {kind}duration="
                f"{self.duration:.4g} s)")

    def _times(self, t):
        t = np.asarray(t, dtype=float)
        flat = np.atleast_1d(t).ravel()
        if not np.all(np.isfinite(flat)):
            raise ValueError("t: has non-finite entries (NaN or inf)")
        tol = 1e-9 * self.duration
        if np.any(flat < -tol):
            raise ValueError(f"t: the trajectory starts at t = 0, got "
                             f"t = {flat.min():.6g}")
        if not self.periodic and np.any(flat > self.duration + tol):
            raise ValueError(f"t: the trajectory ends at t = "
                             f"{self.duration:.6g} s, got t = "
                             f"{flat.max():.6g}")
        return t, np.clip(flat, 0.0, None if self.periodic else self.duration)

    def _derivative(self, t, nu):
        t, flat = self._times(t)
        value = np.asarray(self._path(flat, nu), dtype=float)
        return value.reshape((2,) + t.shape)

    def position(self, t):
        """Return (x, y) at times `t`, shape ``(2,) + shape(t)``.

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        ndarray
            The position (m).
        """
        return self._derivative(t, 0)

    def velocity(self, t):
        """Return (x', y') at times `t`.

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        ndarray
            The velocity (m/s), shape ``(2,) + shape(t)``.
        """
        return self._derivative(t, 1)

    def acceleration(self, t):
        """Return (x'', y'') at times `t`.

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        ndarray
            The acceleration (m/s^2), shape ``(2,) + shape(t)``.
        """
        return self._derivative(t, 2)

    def speed(self, t):
        """Return the linear velocity u_b = |p'(t)| (m/s).

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        ndarray
            The speed, shaped like `t`.
        """
        return np.hypot(*self.velocity(t))

    def _moving(self, t):
        vel = self.velocity(t)
        speed2 = vel[0] ** 2 + vel[1] ** 2
        if np.any(speed2 <= 1e-24):
            stop = np.asarray(t, dtype=float).ravel()[
                np.flatnonzero(speed2.ravel() <= 1e-24)[0]]
            raise ValueError(f"t: the path stops at t = {stop:.6g} s; "
                             f"heading and yaw rate are undefined there")
        return vel, speed2

    def heading(self, t):
        """Return psi_b = atan2(y', x') (rad, wrapped).

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        ndarray
            The heading, shaped like `t`.
        """
        vel, _ = self._moving(t)
        return np.arctan2(vel[1], vel[0])

    def yaw_rate(self, t):
        """Return r_b = (x' y'' - y' x'') / (x'^2 + y'^2) (rad/s).

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        ndarray
            The yaw rate, shaped like `t`.
        """
        vel, speed2 = self._moving(t)
        acc = self.acceleration(t)
        return (vel[0] * acc[1] - vel[1] * acc[0]) / speed2

    def curvature(self, t):
        """Return the signed curvature r_b / u_b (1/m).

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        ndarray
            The curvature, shaped like `t`.
        """
        return self.yaw_rate(t) / self.speed(t)

    def posture(self, t):
        """Return (x, y, psi) at times `t`, shape ``(3,) + shape(t)``.

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        ndarray
            The posture (m, m, rad).
        """
        return np.concatenate([self.position(t),
                               self.heading(t)[None]], axis=0)

    def initial_posture(self):
        """Return the posture (x, y, psi) at t = 0 as a tuple.

        Returns
        -------
        tuple of float
            For ``Scenario(posture_b=...)``.
        """
        return tuple(float(v) for v in self.posture(0.0))

    def u_b(self, t):
        """Return the linear velocity of robot B, for `Scenario.u_b`.

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        ndarray
            The speed (m/s), shaped like `t`.
        """
        return self.speed(t)

    def r_b(self, t):
        """Return the angular velocity of robot B, for `Scenario.r_b`.

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        ndarray
            The yaw rate (rad/s), shaped like `t`.
        """
        return self.yaw_rate(t)


#: Largest turn rate of a reference path (rad/s), 160 turns a second: a
#: hundred times what a wheeled robot turns (Clearpath's Husky: 2 rad/s,
#: a micromouse 30 rad/s). A path beyond it is no robot's reference, and
#: a simulation resolving its turns would need steps of under a
#: millisecond (``circle(radius=1e-9)`` turns at 1e9 rad/s, a lap in 6 ns).
MAX_YAW_RATE = 1e3


def _check_yaw_rate(rate, name, what, advice):
    if not rate <= MAX_YAW_RATE:
        raise ValueError(f"{name}: {what} gives a turn rate of {rate:.3g} "
                         f"rad/s, above MAX_YAW_RATE = {MAX_YAW_RATE:g} "
                         f"rad/s (160 turns a second, a hundred times what a "
                         f"wheeled robot turns); {advice}")


def _point(value, name):
    return as_vector(value, name, 2)


def _angle(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a real number, got {value!r}")
    value = float(value)
    if not np.isfinite(value) or abs(value) > 1e6:
        raise ValueError(f"{name}: must be a finite angle (|angle| <= 1e6 "
                         f"rad), got {value}")
    return value


def straight_line(start=(0.0, 0.0), heading=0.0, speed=1.0, duration=10.0):
    """Return a straight line at constant speed.

    .. math::

        p(t) = p_0 + v t (\\cos\\psi_0, \\sin\\psi_0), \\qquad
        u_b = v, \\quad r_b = 0

    Parameters
    ----------
    start : pair of float, optional
        Start point (m). Default the origin.
    heading : float, optional
        Direction (rad). Default 0 (along x).
    speed : float, optional
        Speed v (m/s), > 0. Default 1.
    duration : float, optional
        Length in time (s), > 0. Default 10.

    Returns
    -------
    Trajectory
        A line of length ``speed * duration``.
    """
    p0 = _point(start, "start")
    psi = _angle(heading, "heading")
    v = as_positive_scalar(speed, "speed")
    direction = np.array([np.cos(psi), np.sin(psi)])[:, None]

    def path(t, nu):
        if nu == 0:
            return p0[:, None] + v * direction * t
        if nu == 1:
            return v * direction * np.ones_like(t)
        return np.zeros((2, t.size))

    return Trajectory(path, duration, name="line")


def circle(center=(0.0, 0.0), radius=1.0, speed=1.0, start_angle=-np.pi / 2,
           clockwise=False):
    """Return a circle at constant speed (periodic).

    .. math::

        p(t) = c + \\rho (\\cos\\theta(t), \\sin\\theta(t)), \\quad
        \\theta = \\theta_0 \\pm \\frac{v}{\\rho} t, \\qquad
        u_b = v, \\quad r_b = \\pm \\frac{v}{\\rho}

    ``circle((0, 6), 4, 2)`` is the reference robot of the paper's
    Sec. 4 (start at (0, 2) heading 0, r_b = 0.5 rad/s).

    Parameters
    ----------
    center : pair of float, optional
        Centre c (m).
    radius : float, optional
        Radius rho (m), > 0.
    speed : float, optional
        Speed v (m/s), > 0.
    start_angle : float, optional
        Polar angle theta_0 of the start point seen from the centre
        (rad). Default -pi/2 (below the centre, heading along +x when
        counter-clockwise).
    clockwise : bool, optional
        Direction of travel. Default counter-clockwise (r_b > 0).

    Returns
    -------
    Trajectory
        Periodic, with `duration` one lap.

    Raises
    ------
    ValueError
        For a bad argument, or a turn rate v / rho above `MAX_YAW_RATE`
        (1e3 rad/s), naming ``radius``.
    """
    c = _point(center, "center")
    rho = as_positive_scalar(radius, "radius")
    v = as_positive_scalar(speed, "speed")
    theta0 = _angle(start_angle, "start_angle")
    if not isinstance(clockwise, (bool, np.bool_)):
        raise TypeError(f"clockwise: expected a bool, got "
                        f"{type(clockwise).__name__}")
    _check_yaw_rate(v / rho, "radius", f"{rho:g} m at speed {v:g} m/s",
                    "enlarge the radius or lower the speed")
    omega = (-1.0 if clockwise else 1.0) * v / rho

    def path(t, nu):
        theta = theta0 + omega * t
        unit = np.array([np.cos(theta), np.sin(theta)])
        if nu == 0:
            return c[:, None] + rho * unit
        if nu == 1:
            return rho * omega * np.array([-unit[1], unit[0]])
        return -rho * omega ** 2 * unit

    return Trajectory(path, 2 * np.pi / abs(omega), periodic=True,
                      name="circle")


def figure_eight(center=(0.0, 0.0), half_width=4.0, half_height=2.0,
                 period=30.0):
    """Return a figure eight, the lemniscate of Gerono (periodic).

    .. math::

        x(t) = c_x + a \\sin\\omega t, \\qquad
        y(t) = c_y + b \\sin 2\\omega t, \\qquad \\omega = 2\\pi / T

    The speed :math:`\\sqrt{a^2\\omega^2\\cos^2\\omega t +
    4 b^2\\omega^2\\cos^2 2\\omega t}` never vanishes (where
    :math:`\\cos\\omega t = 0`, :math:`\\cos 2\\omega t = -1`). The path
    starts at the centre heading :math:`\\operatorname{atan2}(2b, a)` and
    is fastest there (at the crossing), :math:`\\omega\\sqrt{a^2 + 4b^2}`;
    at the tips (:math:`\\omega t = \\pi/2`) :math:`r_b = -a\\omega / 2b`
    and at the tops of the lobes (:math:`\\omega t = \\pi/4`)
    :math:`r_b = -4\\sqrt{2}\\, b\\omega / a`. `check_feasibility`
    gives the peaks.

    Parameters
    ----------
    center : pair of float, optional
        Centre (crossing point) (m).
    half_width, half_height : float, optional
        The half-sizes a and b (m), > 0: the path spans
        [c_x - a, c_x + a] x [c_y - b, c_y + b]. Defaults 4 and 2.
    period : float, optional
        Time T of one figure eight (s), > 0. Default 30.

    Returns
    -------
    Trajectory
        Periodic, with `duration` one period.

    Raises
    ------
    ValueError
        For a bad argument, or a peak turn rate above `MAX_YAW_RATE`
        (1e3 rad/s), naming ``period``.
    """
    c = _point(center, "center")
    a = as_positive_scalar(half_width, "half_width")
    b = as_positive_scalar(half_height, "half_height")
    T = as_positive_scalar(period, "period")
    w = 2 * np.pi / T
    # the peaks: at the tips a w / 2b, at the tops of the lobes 4 sqrt(2) b w / a
    _check_yaw_rate(max(a * w / (2 * b), 4 * np.sqrt(2) * b * w / a),
                    "period", f"{T:g} s on a {2 * a:g} m x {2 * b:g} m figure "
                    f"eight", "lengthen the period")

    def path(t, nu):
        s1, c1 = np.sin(w * t), np.cos(w * t)
        s2, c2 = np.sin(2 * w * t), np.cos(2 * w * t)
        if nu == 0:
            return np.array([c[0] + a * s1, c[1] + b * s2])
        if nu == 1:
            return np.array([a * w * c1, 2 * b * w * c2])
        return np.array([-a * w ** 2 * s1, -4 * b * w ** 2 * s2])

    return Trajectory(path, T, periodic=True, name="figure_eight")


def waypoint_path(points, times=None, *, speed=1.0, closed=False):
    """Return a smooth path through waypoints (a cubic spline).

    Each coordinate is a `scipy.interpolate.CubicSpline` of time through
    the waypoints, so the path is twice continuously differentiable and
    u_b, r_b follow by differential flatness (module docstring). Open
    paths use natural end conditions (zero acceleration, non-zero
    speed, at both ends); closed paths periodic ones.

    .. math::

        p(t_k) = p_k, \\qquad p \\in C^2, \\qquad
        t_{k+1} - t_k = \\frac{\\|p_{k+1} - p_k\\|}{v}
        \\ \\text{(without times)}

    Parameters
    ----------
    points : array_like, (N, 2)
        Waypoints (x, y) in m, N >= 2 (N >= 3 when `closed`); no two
        consecutive points may coincide.
    times : array_like, (N,), optional
        Strictly increasing times of the waypoints (s); shifted so that
        the first is t = 0. Default: chord length over `speed`.
    speed : float, optional
        Mean speed (m/s), > 0, used when `times` is omitted. Default 1.
    closed : bool, optional
        Return to the first point and repeat (periodic spline). With
        `times`, give N + 1 times (the last for the return); a last point
        equal to the first is accepted and not doubled.

    Returns
    -------
    Trajectory
        With the waypoints in ``trajectory.waypoints``.

    Raises
    ------
    ValueError
        If points repeat consecutively, times do not increase, sizes do
        not agree, or the spline stops (speed zero) somewhere -- its
        heading is then undefined; the message names the waypoints.
    """
    pts = as_matrix(points, "points", (None, 2))
    if not isinstance(closed, bool):
        raise TypeError(f"closed: expected a bool, got {type(closed).__name__}")
    if closed and pts.shape[0] > 2 and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    need = 3 if closed else 2
    if pts.shape[0] < need:
        raise ValueError(f"points: need at least {need} waypoints, got "
                         f"{pts.shape[0]}")
    knots = np.vstack([pts, pts[:1]]) if closed else pts
    steps = np.hypot(*np.diff(knots, axis=0).T)
    scale = max(1.0, np.abs(knots).max())
    for k in np.flatnonzero(steps <= 1e-12 * scale):
        raise ValueError(f"points: waypoints {k} and "
                         f"{(k + 1) % pts.shape[0]} coincide at "
                         f"{knots[k].tolist()}; remove the repeat")
    if times is None:
        v = as_positive_scalar(speed, "speed")
        t = np.concatenate([[0.0], np.cumsum(steps) / v])
    else:
        t = as_vector(times, "times", knots.shape[0])
        dt = np.diff(t)
        if np.any(dt <= 0):
            k = int(np.flatnonzero(dt <= 0)[0])
            raise ValueError(f"times: must be strictly increasing; "
                             f"times[{k + 1}] = {t[k + 1]} after "
                             f"times[{k}] = {t[k]}")
        t = t - t[0]
    spline = CubicSpline(t, knots, axis=0,
                         bc_type="periodic" if closed else "natural")

    def path(tt, nu):
        if closed:
            tt = np.mod(tt, t[-1])
        return spline(tt, nu).T

    trajectory = Trajectory(path, t[-1], periodic=closed, name="waypoints",
                            waypoints=pts)
    fine = np.linspace(0.0, t[-1], 200 * knots.shape[0] + 1)
    speeds = trajectory.speed(fine)
    slow = speeds <= 1e-6 * speeds.max()
    if np.any(slow):
        at = fine[np.flatnonzero(slow)[0]]
        # the segment [t_k, t_k+1] holding `at` (the last one at the end)
        k = min(int(np.searchsorted(t, at, side="right")) - 1, t.size - 2)
        raise ValueError(f"points: the spline through waypoints {k} and "
                         f"{(k + 1) % pts.shape[0]} stops (speed 0) "
                         f"near t = {at:.4g} s; its heading is undefined "
                         f"there -- space the waypoints or give times")
    return trajectory
