"""Feasibility of a reference trajectory for a robot's limits."""

import warnings
from typing import NamedTuple

import numpy as np

from .._validation import as_positive_scalar
from .models.robot import RobotOptions
from .scenario import Scenario
from .trajectories import Trajectory
from .models.wheels import wheel_pair

__all__ = ["Violation", "Feasibility", "check_feasibility",
           "check_reference_limits"]


class Violation(NamedTuple):
    """One stretch of a trajectory where a limit is exceeded.

    A named tuple, built by `check_feasibility`; the parameters are its
    fields.

    Parameters
    ----------
    constraint : str
        ``'speed'``, ``'yaw_rate'`` or ``'wheel_speed'``.
    t_start, t_end : float
        First and last sample time of the stretch (s).
    start, end : tuple of 2 floats
        Path points (x, y) at those times (m).
    peak : float
        Worst value in the stretch (m/s, rad/s or rad/s of a wheel).
    t_peak : float
        Time of the peak.
    limit : float
        The limit exceeded.
    """

    constraint: str
    t_start: float
    t_end: float
    start: tuple
    end: tuple
    peak: float
    t_peak: float
    limit: float

    def __str__(self):
        return (f"{self.constraint} {self.peak:.4g} > {self.limit:.4g} "
                f"(peak at t = {self.t_peak:.4g} s) on t in "
                f"[{self.t_start:.4g}, {self.t_end:.4g}] s, from "
                f"({self.start[0]:.3g}, {self.start[1]:.3g}) to "
                f"({self.end[0]:.3g}, {self.end[1]:.3g}) m")


class Feasibility(NamedTuple):
    """Result of `check_feasibility`.

    A named tuple (true when feasible); the parameters are its fields.

    Parameters
    ----------
    feasible : bool
        True when no limit is exceeded at any sample.
    violations : tuple of Violation
        Where and by how much, in time order per constraint.
    peaks : dict
        Largest value of each checked quantity over the path.
    limits : dict
        The limits checked, by constraint.
    time : ndarray
        The sample times.
    """

    feasible: bool
    violations: tuple
    peaks: dict
    limits: dict
    time: np.ndarray

    def __bool__(self):
        return self.feasible

    def __str__(self):
        head = ", ".join(f"{k} peak {self.peaks[k]:.4g} (limit {v:.4g})"
                         for k, v in self.limits.items())
        if self.feasible:
            return f"feasible: {head or 'no limits given'}"
        return "\n".join([f"infeasible: {head}",
                          *(f"  {v}" for v in self.violations)])


def _stretches(bad):
    """Start and end indices of the runs of True in a boolean array."""
    edges = np.diff(np.concatenate([[0], bad.astype(int), [0]]))
    return zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1)


def _reference(source, time):
    """u_b, r_b and robot B's path (2 x n) of a trajectory or scenario.

    A scenario's path is robot B's unicycle integrated from its initial
    posture by the trapezoidal rule (for the report's path points).
    """
    if isinstance(source, Trajectory):
        return source.u_b(time), source.r_b(time), source.position(time)
    u, r = source.velocities(time)
    x0, y0, psi0 = source.posture_b
    step = np.diff(time)
    psi = psi0 + np.concatenate([[0.0], np.cumsum(step * (r[1:] + r[:-1])
                                                  / 2)])
    path = [start + np.concatenate([[0.0], np.cumsum(
        step * (f[1:] + f[:-1]) / 2)])
        for start, f in ((x0, u * np.cos(psi)), (y0, u * np.sin(psi)))]
    return u, r, np.array(path)


def check_feasibility(trajectory, *, max_speed=None, max_yaw_rate=None,
                      robot=None, horizon=None, output_spacing=None):
    """Check a reference trajectory against a robot's limits.

    On the samples :math:`t_k` of [0, horizon] it checks

    .. math::

        u_b(t) \\le u_{max}, \\qquad |r_b(t)| = |\\kappa(t)|\\, u_b(t)
        \\le r_{max}, \\qquad
        \\max\\Big(\\Big|\\frac{u_b/\\kappa_u \\pm b\\, r_b / (2\\kappa_r)}
        {R}\\Big|\\Big) \\le \\omega_{max}

    (curvature :math:`\\kappa`; the last with the wheel radius R, track
    width b, slip gains :math:`\\kappa_u, \\kappa_r` and wheel-speed
    limit of `robot`: a slipping robot must turn its wheels faster).
    The limits bound the reference alone; the controller needs some
    headroom on top to correct errors.

    Parameters
    ----------
    trajectory : Trajectory or Scenario
        The reference path of robot B, or a scenario (its ``u_b``,
        ``r_b`` and robot B's path from ``posture_b``).
    max_speed : float, optional
        Largest linear speed (m/s), > 0.
    max_yaw_rate : float, optional
        Largest angular speed (rad/s), > 0.
    robot : RobotOptions, optional
        Checks the wheel speeds against ``robot.max_wheel_speed`` (if
        set).
    horizon : float, optional
        Horizon (s); default the trajectory's duration, which it may
        exceed only for a periodic trajectory (a scenario's horizon).
    output_spacing : float, optional
        Spacing of the checked time points (s); default horizon / 2000.

    Returns
    -------
    Feasibility
        ``feasible``, the ``violations`` (times, path points, peak), the
        ``peaks`` of each quantity and the ``limits``; ``str()`` of it is
        a readable report.
    """
    if isinstance(trajectory, Scenario):
        T = as_positive_scalar(trajectory.horizon if horizon is None
                               else horizon, "horizon")
    elif isinstance(trajectory, Trajectory):
        T = (trajectory.duration if horizon is None
             else as_positive_scalar(horizon, "horizon"))
        if not trajectory.periodic and T > trajectory.duration * (1 + 1e-9):
            raise ValueError(f"horizon: the trajectory ends at "
                             f"{trajectory.duration:.6g} s, got {T}")
    else:
        raise TypeError(f"trajectory: expected a Trajectory or a Scenario, "
                        f"got {type(trajectory).__name__}")
    dt = (T / 2000 if output_spacing is None
          else as_positive_scalar(output_spacing, "output_spacing"))
    time = np.linspace(0.0, T, max(2, int(np.ceil(T / dt)) + 1))
    u, r, position = _reference(trajectory, time)
    values = {"speed": np.abs(u), "yaw_rate": np.abs(r)}
    limits = {}
    if max_speed is not None:
        limits["speed"] = as_positive_scalar(max_speed, "max_speed")
    if max_yaw_rate is not None:
        limits["yaw_rate"] = as_positive_scalar(max_yaw_rate, "max_yaw_rate")
    if robot is not None:
        if not isinstance(robot, RobotOptions):
            raise TypeError(f"robot: expected a RobotOptions, got "
                            f"{type(robot).__name__}")
        opts = robot.check()
        w_R, w_L = wheel_pair(u / opts.slip[0], r / opts.slip[1],
                           opts.wheel_radius, opts.track_width)
        values["wheel_speed"] = np.maximum(np.abs(w_R), np.abs(w_L))
        if opts.max_wheel_speed is not None:
            limits["wheel_speed"] = opts.max_wheel_speed
    violations = []
    for name, limit in limits.items():
        value = values[name]
        for i, j in _stretches(value > limit):
            k = i + int(np.argmax(value[i:j + 1]))
            violations.append(Violation(
                name, float(time[i]), float(time[j]),
                tuple(position[:, i].tolist()), tuple(position[:, j].tolist()),
                float(value[k]), float(time[k]), limit))
    peaks = {name: float(value.max()) for name, value in values.items()}
    return Feasibility(not violations, tuple(violations), peaks, limits, time)


def check_reference_limits(scenario, horizon, stacklevel=3):
    """Refuse a scenario whose reference its command limits cannot follow.

    `check_feasibility` of the checked `scenario` over [0, horizon]:
    robot B's speed and turn rate above ``scenario.limits`` (the limits
    every controller is built for, and clips its commands to) is a
    `ValueError` naming ``limits``: no controller can follow such a
    reference, robot A falls behind and drifts off. Wheel speeds above
    the wheel-speed limit of a `RobotOptions` robot only warn (naming
    ``max_wheel_speed``): a run that saturates its wheels is a legal
    experiment, and the windup guard of `mrac_control.twr.simulate`
    stops it when the commands wind up.

    Raises
    ------
    ValueError
        Naming ``limits``, with the first violation and the report.

    Warns
    -----
    UserWarning
        Naming ``max_wheel_speed``, with the peak wheel speed.
    """
    limits = scenario.limits
    robot = (scenario.robot if isinstance(scenario.robot, RobotOptions)
             and scenario.robot.max_wheel_speed is not None else None)
    if limits is None and robot is None:
        return
    report = check_feasibility(
        scenario, horizon=horizon, robot=robot,
        max_speed=None if limits is None else limits.speed,
        max_yaw_rate=None if limits is None else limits.turn_rate)
    if report:
        return
    worst = {v.constraint: v for v in reversed(report.violations)}
    for constraint in ("speed", "yaw_rate"):
        if constraint in worst:
            v = worst[constraint]
            raise ValueError(
                f"limits: robot B's {constraint.replace('_', ' ')} reaches "
                f"{v.peak:.4g} (at t = {v.t_peak:.4g} s), beyond the "
                f"limit {v.limit:.4g} of scenario.limits: no controller "
                f"can follow this reference, robot A would fall behind "
                f"and drift off; raise the limits or slow the reference "
                f"down ({str(report).splitlines()[0]})")
    v = worst["wheel_speed"]
    warnings.warn(
        f"max_wheel_speed: robot B's path needs wheel speeds up to "
        f"{v.peak:.4g} rad/s (at t = {v.t_peak:.4g} s), beyond robot A's "
        f"limit {v.limit:.4g} rad/s: robot A cannot follow it and its "
        f"commands will saturate (the windup guard stops the run if they "
        f"wind up)", UserWarning, stacklevel=stacklevel)
