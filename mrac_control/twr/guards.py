"""Safe defaults of a tracking run: velocity bounds and windup.

`simulate` stops a run whose commanded velocities run away, on top of
the gain bound and step budget of `mrac_control.sim.guards`:

- without a wheel-speed limit, :math:`|u_a|` (m/s) and :math:`|r_a|`
  (rad/s) stay below `DEFAULT_VELOCITY_BOUND`;
- with one (``RobotOptions(max_wheel_speed=w)``), the commands stay below
  `DEFAULT_WINDUP_FACTOR` (10) times what the wheels can deliver,
  :math:`|u_a| < f R w`, :math:`|r_a| < 2 f R w / b`. A law that commands
  that much more than the robot can do is integrating a tracking error
  the saturated wheels cannot correct: saturation windup, reported as
  such (``DivergenceError.reason == 'windup'``).

The batch and fused paths (`mrac_control.twr.batch`) apply the same
bounds through `command_bounds` and restate a stop with `windup_error`.
"""

import numpy as np

from .._validation import as_budget
from ..sim.guards import DivergenceError
from .models.robot import RobotOptions
from .models.wheels import wheel_pair

__all__ = ["DEFAULT_VELOCITY_BOUND", "DEFAULT_WINDUP_FACTOR",
           "COMMAND_SIGNALS", "velocity_bounds", "command_bounds",
           "loop_command_bounds", "wheel_limits", "windup_error",
           "restated_response"]

#: Default bound on the commanded velocities ``|u_a|`` (m/s) and ``|r_a|``
#: (rad/s) of robot A. The paper's scenarios command at most 13.4 m/s
#: (the circle started 4 m off).
DEFAULT_VELOCITY_BOUND = 1e3
#: Default windup factor: with a wheel-speed limit, a command above this
#: many times the deliverable velocity is saturation windup. On the
#: paper's circle the runs that track (limit 40 rad/s clipped, 30 rad/s
#: scaled) command at most 3.7 times the limit in wheel speed; the runs
#: that wind up (30 or 20 rad/s clipped, 25 rad/s scaled; final errors
#: 1.3 to 6.9 m) pass 110 times, and 10 times between t = 8.8 and 11.2 s.
DEFAULT_WINDUP_FACTOR = 10.0
#: The loop outputs the velocity and windup bounds apply to.
COMMAND_SIGNALS = ("u_a", "r_a")


def velocity_bounds(robot=None, velocity_bound="auto", windup_factor="auto",
                    initial=None):
    """Return the bounds on the commanded velocities of a run.

    .. math::

        |u_a| < \\min\\big(\\bar v, f \\max(R \\omega_{max}, |u_a(0)|)\\big),
        \\qquad
        |r_a| < \\min\\big(\\bar v, f \\max(2 R \\omega_{max} / b,
        |r_a(0)|)\\big)

    The windup bound is f times what the wheels can deliver, or f times
    the command at t = 0 when that is larger (a start far off the
    reference commands more than the wheels deliver at first, without
    any windup yet).

    Parameters
    ----------
    robot : RobotOptions, optional
        Robot A's options; the windup bounds apply when it has a
        ``max_wheel_speed``.
    velocity_bound : 'auto', float or None, optional
        :math:`\\bar v`; ``'auto'``: `DEFAULT_VELOCITY_BOUND`; None: none.
    windup_factor : 'auto', float or None, optional
        The factor f > 1; ``'auto'``: `DEFAULT_WINDUP_FACTOR`; None: no
        windup bound.
    initial : dict, optional
        The commands at t = 0 by label (``'u_a'``, ``'r_a'``); default 0.

    Returns
    -------
    dict
        Bound by signal label (``'u_a'``, ``'r_a'``), for the ``bounds``
        of `mrac_control.sim.guards.guarded_response`; may be empty.

    Raises
    ------
    ValueError, TypeError
        If a bound is not 'auto', None or a number > 0, or the factor is
        not > 1.
    """
    vbar = as_budget(velocity_bound, "velocity_bound", DEFAULT_VELOCITY_BOUND)
    factor = as_budget(windup_factor, "windup_factor", DEFAULT_WINDUP_FACTOR)
    if factor is not None and factor <= 1:
        raise ValueError(f"windup_factor: must be > 1, got {factor}")
    bounds = {} if vbar is None else {"u_a": vbar, "r_a": vbar}
    limit = None if robot is None else robot.max_wheel_speed
    initial = initial or {}
    if limit is not None and factor is not None:
        R, b = robot.wheel_radius, robot.track_width
        for label, deliverable in (("u_a", R * limit),
                                   ("r_a", 2 * R * limit / b)):
            start = abs(float(initial.get(label, 0.0)))
            bounds[label] = min(bounds.get(label, np.inf),
                                factor * max(deliverable, start))
    return bounds


def command_bounds(initial, robot=None, velocity_bound="auto",
                   windup_factor="auto", run=None):
    """Return the bounds of a run, refusing a run that starts at one.

    Parameters
    ----------
    initial : dict
        The commands at t = 0 by label (`COMMAND_SIGNALS`).
    robot, velocity_bound, windup_factor : optional
        As `velocity_bounds`.
    run : str, optional
        The run the message names, e.g. ``'scenarios[3]'``.

    Returns
    -------
    dict
        `velocity_bounds` of the run.

    Raises
    ------
    ValueError
        Naming ``velocity_bound``, if a command at t = 0 already reaches
        its bound (or for a bad option, as `velocity_bounds`).
    """
    bounds = velocity_bounds(robot, velocity_bound, windup_factor, initial)
    where = "" if run is None else f"{run}: "
    for label, bound in bounds.items():
        if not abs(initial[label]) < bound:
            raise ValueError(f"velocity_bound: {where}the initial command "
                             f"{label} = {initial[label]:.4g} already "
                             f"reaches its bound {bound:.4g}")
    return bounds


def loop_command_bounds(loop, x0, u0, robot=None, velocity_bound="auto",
                        windup_factor="auto"):
    """Return `command_bounds` of a tracking loop started at (x0, u0).

    Parameters
    ----------
    loop : control.InputOutputSystem
        A loop with the outputs `COMMAND_SIGNALS`.
    x0, u0 : array_like
        Its state and inputs at t = 0.
    robot, velocity_bound, windup_factor : optional
        As `velocity_bounds`.

    Returns
    -------
    dict
        The bounds by label.
    """
    y0 = loop.output(0.0, x0, u0)
    labels = list(loop.output_labels)
    initial = {label: float(y0[labels.index(label)])
               for label in COMMAND_SIGNALS}
    return command_bounds(initial, robot, velocity_bound, windup_factor)


def wheel_limits(scenario):
    """Return the `RobotOptions` of a scenario's robot A, or None.

    The robot whose wheel-speed limit `velocity_bounds` and
    `windup_error` read (a dynamic robot has none).

    Parameters
    ----------
    scenario : Scenario
        A checked scenario.

    Returns
    -------
    RobotOptions or None
    """
    robot = scenario.robot
    return robot if isinstance(robot, RobotOptions) else None


def windup_error(error, robot):
    """Return `error` restated as saturation windup, or unchanged.

    A divergence of a robot with a wheel-speed limit is windup when, at
    the last output time before it, the commanded wheel speed exceeded
    the limit (the wheels were saturated while the law ran away).

    Parameters
    ----------
    error : DivergenceError
        The divergence of a run, with its partial response.
    robot : RobotOptions or None
        Robot A's (checked) options.

    Returns
    -------
    DivergenceError
        A new error with ``reason='windup'`` and a message that says so,
        or `error` itself.
    """
    limit = None if robot is None else robot.max_wheel_speed
    response = error.response
    if limit is None or response is None or error.reason in ("steps",
                                                             "wall_time"):
        return error
    labels = list(response.output_labels)
    k = int(np.searchsorted(response.time, error.time, side="right")) - 1
    cmd = {"u_a": 0.0, "r_a": 0.0}
    if k >= 0:
        cmd = {label: float(response.outputs[labels.index(label), k])
               for label in cmd}
    if error.signal in cmd and np.isfinite(error.value):
        cmd[error.signal] = error.value
    u_a, r_a = cmd["u_a"], cmd["r_a"]
    wheel = float(np.max(np.abs(wheel_pair(u_a, r_a, robot.wheel_radius,
                                        robot.track_width))))
    if not wheel > limit:
        return error
    what = str(error).split(": ", 1)[-1]
    message = (f"saturation windup at t = {error.time:.6g}: {what} -- the "
               f"commanded wheel speed is {wheel:.4g} rad/s, {wheel / limit:.3g}"
               f" times max_wheel_speed = {limit:g} rad/s, so the adaptive "
               f"law integrates a tracking error the saturated wheels cannot "
               f"correct. Lower the learning rates, use a robust "
               f"modification (law_options), raise max_wheel_speed, or pass "
               f"windup_factor=None, velocity_bound=None and gain_bound=None "
               f"to let it run")
    return DivergenceError(message, time=error.time, signal=error.signal,
                           value=error.value, bound=error.bound,
                           response=response, reason="windup")


def restated_response(response, robot, on_divergence, **info):
    """Return a tracking run's response with its stop restated as windup.

    Parameters
    ----------
    response : SimulationResponse
        The run, flagged (not raised) on divergence.
    robot : RobotOptions or None
        As `windup_error`.
    on_divergence : {'raise', 'flag'}
        Raise the (restated) error, or return the response with it.
    **info
        Further entries of the response (e.g. ``scenario``).

    Returns
    -------
    SimulationResponse

    Raises
    ------
    DivergenceError
        The run's, when ``on_divergence='raise'``.
    """
    error = response.divergence
    if error is not None:
        error = windup_error(error, robot)
    response = response.replace(divergence=error, **info)
    if error is not None and on_divergence == "raise":
        raise error
    return response
