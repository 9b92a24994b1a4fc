"""A controller driving a physics robot: the run loop, engine-independent.

`simulate_physics` starts a robot (`Robot`) in an engine's world at the
trajectory's initial posture plus an offset, and at each sample hands
the controller the measured posture (and, for an inner loop, the
measured body velocities), clips its command to the robot's limits,
turns it into wheel speeds from the robot's geometry and holds them over
the sample. The response carries the signals of
`mrac_control.twr.simulate` and the physics ones (`PHYSICS_OUTPUTS`).
"""

import math
import dataclasses
from dataclasses import dataclass

import numpy as np

from ..._budget import PHYSICS_SAMPLE_COST, PHYSICS_STEP_COST, check_time
from ..._validation import as_positive_scalar, as_sample_time, as_vector
from ..control.inner_loop import InnerLoop, as_inner_loop
from ..control.registry import CONTROLLERS
from ..feasibility import check_feasibility
from ..models.limits import CommandLimits
from ..models.noise import as_seed
from ..stepping import TrackingController
from ..trajectories import Trajectory
from ..trajectory_scenario import trajectory_scenario
from .engines import engine_world
from .recorder import DEMAND_BOUND, PHYSICS_OUTPUTS, Recorder
from .robot import Robot, husky

__all__ = ["PhysicsOptions", "HeldCommand", "simulate_physics",
           "PHYSICS_OUTPUTS", "DEMAND_BOUND"]


@dataclass(frozen=True)
class PhysicsOptions:
    """Options of a physics run, checked at creation.

    Parameters
    ----------
    time_step : float, optional
        Largest physics step (s), > 0; the run uses the largest step
        that divides the sample time into equal steps not beyond it.
        Default None, the engine's (``DEFAULT_TIME_STEP`` of its world).
    position_noise, heading_noise : float, optional
        Standard deviations (m, rad), >= 0, of white noise on the
        measured posture, drawn from the run's seed. Default 0.
    velocity_noise : float, optional
        Standard deviation, >= 0, of white noise on the measured body
        velocities (m/s and rad/s) handed to an inner loop. Default 0.
    friction_change : (float, float), optional
        ``(time, friction)``: at the first sample at or after `time` (s,
        >= 0) the wheel-ground friction becomes `friction` (> 0).
        Default None.
    flip_angle : float, optional
        Tilt of the body from upright (rad), in (0, pi), beyond which
        the robot counts as flipped. Default 60 degrees.
    unwrap_heading : bool, optional
        False (default) hands the engine's yaw and the reference heading
        to the controller wrapped to (-pi, pi], as a real robot reports
        them; True unwraps them continuously first.

    Raises
    ------
    ValueError, TypeError
        For a value out of range or of the wrong type; the message names
        the field.
    """

    time_step: float = None
    position_noise: float = 0.0
    heading_noise: float = 0.0
    velocity_noise: float = 0.0
    friction_change: tuple = None
    flip_angle: float = math.radians(60.0)
    unwrap_heading: bool = False

    def __post_init__(self):
        if self.time_step is not None:
            as_positive_scalar(self.time_step, "time_step")
        for name in ("position_noise", "heading_noise", "velocity_noise"):
            as_positive_scalar(getattr(self, name), name, allow_zero=True)
        as_positive_scalar(self.flip_angle, "flip_angle")
        if not self.flip_angle < math.pi:
            raise ValueError(f"flip_angle: must be < pi, got "
                             f"{self.flip_angle}")
        if not isinstance(self.unwrap_heading, bool):
            raise TypeError(f"unwrap_heading: expected a bool, got "
                            f"{type(self.unwrap_heading).__name__}")
        if self.friction_change is not None:
            change = tuple(self.friction_change)
            if len(change) != 2:
                raise ValueError(f"friction_change: expected (time, "
                                 f"friction), got {self.friction_change!r}")
            object.__setattr__(self, "friction_change", (
                as_positive_scalar(change[0], "friction_change",
                                   allow_zero=True),
                as_positive_scalar(change[1], "friction_change")))


class HeldCommand:
    """An open-loop controller: the same command at every sample.

    For open-loop runs (what the robot does with a given command), in
    place of a `TrackingController`.

    Parameters
    ----------
    u, r : float
        Forward speed (m/s) and turn rate (rad/s) to command, finite.
    sample_time : float, optional
        Sample time (s), > 0. Default 0.02.
    """

    def __init__(self, u, r, sample_time=0.02):
        self.command = (float(as_vector(u, "u", 1)[0]),
                        float(as_vector(r, "r", 1)[0]))
        self.sample_time = as_sample_time(sample_time, "sample_time",
                                          allow_continuous=False)

    def step(self, t, measured_posture, reference):
        """Return the held command, whatever the posture.

        Parameters
        ----------
        t : float
            Time of the sample (s), unused.
        measured_posture : sequence of 3 floats
            Unused.
        reference : sequence of 5 floats
            Unused.

        Returns
        -------
        (float, float)
            The command (u, r).
        """
        return self.command


def _sample_time(controller, Ts, discretization, inner_loop, design):
    """The run's sample time; a controller object checked on the way."""
    if isinstance(controller, str):
        if controller not in CONTROLLERS:
            raise ValueError(f"controller: unknown name {controller!r}; "
                             f"choose one of {sorted(CONTROLLERS)}")
        return 0.02 if Ts is None else Ts
    for label, value in (("discretization", discretization),
                         ("inner_loop", inner_loop),
                         ("design_limits", design)):
        if value is not None:
            raise ValueError(f"{label}: only for a controller given by "
                             f"name; a TrackingController has its own")
    if not callable(getattr(controller, "step", None)):
        raise TypeError(f"controller: expected a controller name or an "
                        f"object with step(t, measured_posture, reference)"
                        f" such as TrackingController, got "
                        f"{type(controller).__name__}")
    own = getattr(controller, "sample_time", None)
    if Ts is not None and own is not None and own != Ts:
        raise ValueError(f"controller: sampled at sample_time = {own}, not "
                         f"the given sample_time = {Ts}")
    if Ts is None and own is None:
        raise ValueError("sample_time: needed for a controller without a "
                         "sample_time")
    return float(own) if Ts is None else Ts


def _design_limits(value, robot_limits):
    """The limits a named controller is built for (or None)."""
    if isinstance(value, CommandLimits):
        return value
    if value is None or isinstance(value, bool):
        return robot_limits if value in (None, True) else None
    if isinstance(value, dict):
        fields = {f.name for f in dataclasses.fields(CommandLimits)}
        unknown = sorted(set(value) - fields)
        if unknown:
            raise TypeError(f"design_limits: {unknown[0]!r} is not a field "
                            f"of CommandLimits ({sorted(fields)})")
        return dataclasses.replace(robot_limits, **value)
    raise TypeError(f"design_limits: expected a bool, a CommandLimits or a "
                    f"dict of its fields, got {type(value).__name__}")


def physics_inner_loop(inner_loop, geometry):
    """The inner loop for a physics robot, with the drive its wheels give.

    A robot that turns on its wheels (two driven wheels, a caster:
    wheelbase 0) has velocity servos faster than the adaptive loop's
    lag in both channels: ``drive='servo'``
    (`mrac_control.twr.control.inner_adaptive.velocity_adaptive_loop`).
    A skid steer (driven wheels one behind the other) turns by sliding
    them sideways, a friction-limited lag: ``drive='lag'``. A ``drive``
    given is kept.
    """
    inner_loop = as_inner_loop(inner_loop)
    if inner_loop is None or inner_loop.kind != "adaptive" \
            or "drive" in inner_loop.options:
        return inner_loop
    drive = "servo" if geometry.wheelbase == 0.0 else "lag"
    return InnerLoop("adaptive", {**inner_loop.options, "drive": drive})


def _check_feasible(trajectory, times, limits):
    """Refuse a reference the robot cannot follow within its limits."""
    report = check_feasibility(trajectory, max_speed=limits.speed,
                               max_yaw_rate=limits.turn_rate,
                               horizon=times[-1],
                               output_spacing=times[1] - times[0])
    if not report:
        worst = report.violations[0]
        what = worst.constraint.replace("_", " ")
        raise ValueError(f"trajectory: its {what} reaches {worst.peak:.4g} "
                         f"(at t = {worst.t_peak:.4g} s), beyond the "
                         f"robot's limit {worst.limit:.4g}: no controller "
                         f"can follow it; "
                         f"slow the trajectory down ({report})")


def _reference(trajectory, times, unwrap):
    """Rows x_b, y_b, psi_b, u_b, r_b at the sample times."""
    x_b, y_b = trajectory.position(times)
    psi_b = trajectory.heading(times)
    if unwrap:
        psi_b = np.unwrap(psi_b)
    return np.vstack([x_b, y_b, psi_b, trajectory.speed(times),
                      trajectory.yaw_rate(times)])


def simulate_physics(controller, trajectory, horizon=None, *, robot=None,
                     engine="bullet", sample_time=None,
                     offset=(0.0, 0.0, 0.0), seed=0, options=None,
                     discretization=None, inner_loop=None,
                     design_limits=None, time_limit=None):
    """Simulate a physics robot tracking a trajectory, sampled.

    Robot A is `robot` in the `engine`'s world, its tracked point started
    at the trajectory's initial posture plus `offset` and left to settle
    for 0.25 s; the reference robot B follows the trajectory. At each
    sample :math:`t_k = k T_s`, k = 0, ..., N - 1, the controller reads
    the measured posture and the reference :math:`(x_b, y_b, \\psi_b,
    u_b, r_b)(t_k)` and returns :math:`(u_a, r_a)`; these are clipped to
    the robot's limits (``max_speed``, ``max_turn_rate`` of its resolved
    `DriveGeometry`), turned into wheel speeds

    .. math::

        \\omega_{R,L} = \\frac{u \\pm b r / 2}{R}

    with the robot's R and b, and held over the sample (equal physics
    steps, ``ceil(sample_time / time_step)`` of them). One engine
    instance per call, created and freed here, so runs go on an
    executor; equal arguments give equal results, bit for bit.

    Parameters
    ----------
    controller : str or TrackingController
        A key of `CONTROLLERS` (the sampled controller of the
        trajectory's scenario is built, see `trajectory_scenario`, with
        the robot's limits and `inner_loop`), or an object with
        ``step(t, measured_posture, reference)`` returning ``(u_a,
        r_a)`` such as `HeldCommand`; a `TrackingController` with an
        inner loop is also given the measured body velocities
        (``measured_velocity``).
    trajectory : Trajectory
        The reference, e.g. ``circle(radius=4, speed=0.8)``.
    horizon : float, optional
        Horizon (s), >= `sample_time`; default the trajectory's
        duration. The samples run to the last multiple of `sample_time`
        not beyond it.
    robot : Robot, optional
        The robot; default `husky`.
    engine : {'bullet', 'mujoco'}, optional
        The physics engine (default ``'bullet'``), an optional extra.
    sample_time : float, optional
        Sample time (s), > 0. Default the controller's ``sample_time``,
        else 0.02.
    offset : sequence of 3 floats, optional
        Start offset of robot A from the trajectory's start (m, m, rad).
    seed : int, optional
        Seed (>= 0) of the measurement noise (`numpy.random.default_rng`).
    options : PhysicsOptions, optional
        Physics step, noise, a mid-run friction change, flip angle,
        heading unwrapping. Default ``PhysicsOptions()``.
    discretization : str, optional
        Rule of the sampled law of a named controller (default
        ``'euler'``).
    inner_loop : None, {'pi', 'adaptive'} or InnerLoop, optional
        An inner velocity loop for a named controller, closed on the
        robot's measured body velocities. Default None.
    design_limits : None, bool, CommandLimits or dict, optional
        The limits a named controller is built for: None (default) or
        True, the robot's; a `CommandLimits`; a dict of its fields to
        change on the robot's (e.g. ``{'hold_gains': 'outward'}``);
        False, none (the commands are clipped at the robot all the
        same). Only for a named controller.
    time_limit : float, optional
        Limit (s) of the run's computing time, estimated before the
        engine starts from its samples (horizon / sample_time) and
        physics steps (`mrac_control._budget.PHYSICS_SAMPLE_COST`,
        `PHYSICS_STEP_COST`); a run estimated beyond it is refused with a
        `mrac_control._budget.TimeBudgetError` naming ``sample_time``.
        Default None: 600 s.

    Returns
    -------
    SimulationResponse
        At the samples: outputs `TRACKING_OUTPUTS` (the posture the
        controller read and the true error, heading continuous),
        `CONTROL_OUTPUTS` (the commands, held from :math:`t_k`; the last
        sample repeats the one before) and `PHYSICS_OUTPUTS`; inputs
        ``u_b, r_b``; states the controller's, by block. ``engine`` is
        the engine's name; ``divergence`` the `DivergenceError` of a
        non-finite command or of a demand beyond `DEMAND_BOUND` times
        the limits, which stopped the run there, else None. Its ``info``
        also holds ``flipped``, ``flip_time`` (s or None),
        ``controller``, ``geometry`` (the `DriveGeometry`), ``robot``,
        ``engine``, ``time_step`` (the physics step, s), ``options`` and
        ``trajectory``.

    Raises
    ------
    ValueError, TypeError
        For a bad argument or option, a model whose drive cannot be
        found, or a trajectory beyond the robot's limits; the message
        names the argument.
    ImportError
        If the engine's extra is missing (one line naming it).

    Examples
    --------
    >>> from mrac_control import twr
    >>> from mrac_control.twr import physics
    >>> run = physics.simulate_physics(
    ...     "kanayama", twr.circle(radius=2, speed=0.5), horizon=1.0,
    ...     robot=physics.caster_robot())
    >>> run.engine, run.info["flipped"]
    ('bullet', False)
    """
    return _simulate(controller, trajectory, horizon, robot, engine,
                     sample_time, offset, seed, options, discretization,
                     inner_loop, design_limits, time_limit=time_limit)


def _check_cost(engine, horizon, Ts, substeps, time_limit):
    """Refuse a run whose samples and physics steps exceed the budget."""
    count = horizon / Ts
    check_time(count, PHYSICS_SAMPLE_COST + substeps * PHYSICS_STEP_COST.get(
        engine, max(PHYSICS_STEP_COST.values())), time_limit, "sample_time",
        f"{Ts:g} s over horizon = {horizon:g} s gives {count:.3g} samples "
        f"of {substeps} {engine} physics step(s) each",
        "raise sample_time or shorten horizon", unit="sample")


def _simulate(controller, trajectory, horizon, robot, engine, sample_time,
              offset, seed, options, discretization, inner_loop,
              design_limits, info=None, time_limit=None):
    """`simulate_physics`; `info(world)` adds to or overrides the info."""
    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory: expected a Trajectory, got "
                        f"{type(trajectory).__name__}")
    robot = husky() if robot is None else robot
    if not isinstance(robot, Robot):
        raise TypeError(f"robot: expected a Robot, got "
                        f"{type(robot).__name__}")
    options = PhysicsOptions() if options is None else options
    if not isinstance(options, PhysicsOptions):
        raise TypeError(f"options: expected a PhysicsOptions, got "
                        f"{type(options).__name__}")
    world_class = engine_world(engine)
    Ts = None if sample_time is None else as_sample_time(
        sample_time, "sample_time", allow_continuous=False)
    delta = as_vector(offset, "offset", 3)
    scenario = trajectory_scenario(trajectory, offset=delta, horizon=horizon)
    Ts = _sample_time(controller, Ts, discretization, inner_loop,
                      design_limits)
    if scenario.horizon < Ts:
        raise ValueError(f"horizon: shorter than one sample (sample_time = "
                         f"{Ts:g} s), got {scenario.horizon:g}")
    rng = np.random.default_rng(as_seed(seed, "seed"))
    step = options.time_step or world_class.DEFAULT_TIME_STEP
    substeps = int(np.ceil(Ts / step * (1 - 1e-12)))
    _check_cost(engine, scenario.horizon, Ts, substeps, time_limit)
    count = int(np.floor(scenario.horizon / Ts * (1 + 1e-12)))
    times = Ts * np.arange(count + 1)
    with world_class(robot, scenario.posture_a, Ts / substeps) as world:
        g = world.geometry
        limits = CommandLimits(g.max_speed, g.max_turn_rate,
                               acceleration=g.max_acceleration)
        design = _design_limits(design_limits, limits)
        scenario = scenario.replace(
            limits=design if isinstance(controller, str) else None,
            inner_loop=physics_inner_loop(inner_loop, g))
        if isinstance(controller, str):
            controller = TrackingController(scenario, Ts,
                                            controller=controller,
                                            discretization=discretization)
        _check_feasible(trajectory, times, limits)
        run = Recorder(controller, options, g, scenario, rng, engine)
        run.go(world, times, _reference(trajectory, times,
                                        options.unwrap_heading), substeps)
        extra = {"controller": controller, "geometry": g, "robot": robot,
                 "time_step": world.time_step,
                 "options": options, "trajectory": trajectory}
        if info is not None:
            extra.update(info(world))
    return run.response(f"{engine}_{robot.name}", engine, extra)
