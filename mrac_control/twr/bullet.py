"""A physics-engine robot: Clearpath's Husky in Bullet.

A robot the package did not write: `pybullet_data`'s Husky (a four-wheel
skid-steer robot of about 50 kg), simulated by Bullet headless, driven by
any `TrackingController` at a sample time `sample_time`. At each sample the
controller reads the measured posture (Bullet's base position and yaw)
and the reference of a `Trajectory`; its commands are clipped to the
robot's limits, turned into wheel speeds from the nominal geometry,
:math:`\\omega_{R,L} = (u \\pm b r / 2) / R`, and held for the sample
by the wheel motors (Bullet's velocity control, with a torque limit)
over several physics steps. The result is a `control.TimeResponseData`
with the signals of `mrac_control.twr.simulate`, so
`mrac_control.twr.metrics.tracking_metrics` and the plots read it.

The Husky is one robot of `mrac_control.twr.physics` (its
`~mrac_control.twr.physics.husky`), and `simulate_bullet` is
`~mrac_control.twr.physics.simulate_physics` on it with the options of
`HuskyOptions`: the same numbers, bit for bit. Needs the optional extra
``bullet`` (``pip install "mrac_control[bullet]"``); `mrac_control.twr`
does not import this module.
"""

import math
from dataclasses import dataclass
from typing import NamedTuple

from .._validation import as_positive_scalar
from .physics.engines import engine_world
from .physics.recorder import DEMAND_BOUND, PHYSICS_OUTPUTS
from .physics.robot import Robot, model_path
# HeldCommand's old home: importable from here, public in physics
from .physics.run import HeldCommand, PhysicsOptions, _simulate  # noqa: F401

BulletWorld = engine_world("bullet")     # ImportError naming the extra

__all__ = ["simulate_bullet", "husky_geometry", "HuskyOptions",
           "HuskyGeometry", "BULLET_OUTPUTS", "DEMAND_BOUND"]

#: Outputs after `TRACKING_OUTPUTS` and `CONTROL_OUTPUTS`: true posture
#: (heading continuous), measured body velocities, the applied (clipped)
#: commands, the wheel-speed commands and the measured wheel speeds, the
#: body's tilt from upright (rad), whether it flipped (0 or 1, kept),
#: and the outer controller's demand before any clipping or inner loop
#: (`mrac_control.twr.physics.run.PHYSICS_OUTPUTS`).
BULLET_OUTPUTS = PHYSICS_OUTPUTS

#: Bullet's default physics step (s); a run uses it or the largest
#: divisor of the sample time below it.
BULLET_TIME_STEP = BulletWorld.DEFAULT_TIME_STEP


@dataclass(frozen=True)
class HuskyOptions:
    """Options of the Bullet Husky, checked at creation.

    Parameters
    ----------
    max_speed : float
        Forward-speed limit (m/s), > 0; commands are clipped to it.
        Default 1.0, Clearpath's figure for the Husky.
    max_turn_rate : float
        Turn-rate limit (rad/s), > 0. Default 2.0 (Clearpath).
    motor_force : float
        Largest torque of each wheel motor (N m), > 0, the ``force`` of
        Bullet's velocity control. Default 50.
    friction : float
        Lateral (Coulomb) friction coefficient of the wheels, > 0; Bullet
        multiplies it by the ground's (1.0). Default 1.0, the URDF's.
    time_step : float
        Largest physics step (s), > 0. Default 1/240 s, Bullet's.
    flip_angle : float
        Tilt of the body from upright (rad), in (0, pi), beyond which
        the robot counts as flipped. Default 60 degrees.
    unwrap_heading : bool
        False (default) hands Bullet's yaw and the reference heading to
        the controller wrapped to (-pi, pi], as a real robot reports
        them (the package's controllers wrap the heading error); True
        unwraps them continuously first, for a controller of one's own
        that needs continuous headings.
    position_noise, heading_noise : float
        Standard deviations (m, rad), >= 0, of white noise added to the
        measured posture, drawn from the run's seed. Default 0.
    urdf : str
        The robot's URDF, a path or a name inside `pybullet_data`.
        Default ``'husky/husky.urdf'``.
    """

    max_speed: float = 1.0
    max_turn_rate: float = 2.0
    motor_force: float = 50.0
    friction: float = 1.0
    time_step: float = BULLET_TIME_STEP
    flip_angle: float = math.radians(60.0)
    unwrap_heading: bool = False
    position_noise: float = 0.0
    heading_noise: float = 0.0
    urdf: str = "husky/husky.urdf"

    def __post_init__(self):
        for name in ("max_speed", "max_turn_rate", "motor_force",
                     "friction", "time_step", "flip_angle"):
            as_positive_scalar(getattr(self, name), name)
        for name in ("position_noise", "heading_noise"):
            as_positive_scalar(getattr(self, name), name, allow_zero=True)
        if not self.flip_angle < math.pi:
            raise ValueError(f"flip_angle: must be < pi, got "
                             f"{self.flip_angle}")
        if not isinstance(self.unwrap_heading, bool):
            raise TypeError(f"unwrap_heading: expected a bool, got "
                            f"{type(self.unwrap_heading).__name__}")
        if not isinstance(self.urdf, str):
            raise TypeError(f"urdf: expected a str, got "
                            f"{type(self.urdf).__name__}")


class HuskyGeometry(NamedTuple):
    """The Husky's geometry, as read from its URDF by Bullet.

    Parameters
    ----------
    wheel_radius : float
        Radius R of the wheels' collision cylinders (m).
    track_width : float
        Lateral distance b between the left and right wheels (m).
    wheelbase : float
        Distance between the front and rear axles (m).
    left_joints, right_joints : tuple of int
        Indices of the wheel joints on each side (front first).
    joint_signs : tuple of float
        For the joints ``left_joints + right_joints``, +1 when a positive
        joint speed rolls the robot forward, else -1.
    chassis_mass : float
        Mass of the link ``base_link`` (kg), the chassis.
    total_mass : float
        Mass of the whole robot in Bullet (kg).
    """

    wheel_radius: float
    track_width: float
    wheelbase: float
    left_joints: tuple
    right_joints: tuple
    joint_signs: tuple
    chassis_mass: float
    total_mass: float

    @property
    def wheel_joints(self):
        """The four wheel joints, sorted."""
        return tuple(sorted(self.left_joints + self.right_joints))


def _husky_robot(robot):
    """The physics layer's `Robot` of a `HuskyOptions`."""
    try:
        model_path(robot.urdf)
    except ValueError as exc:
        raise ValueError(f"urdf: cannot load {robot.urdf!r} ({exc})") \
            from None
    return Robot(robot.urdf, max_speed=robot.max_speed,
                 max_turn_rate=robot.max_turn_rate,
                 motor_torque=robot.motor_force, friction=robot.friction,
                 name="husky" if robot.urdf == "husky/husky.urdf" else "")


def _husky_options(robot):
    """The physics layer's `PhysicsOptions` of a `HuskyOptions`."""
    return PhysicsOptions(time_step=robot.time_step,
                          position_noise=robot.position_noise,
                          heading_noise=robot.heading_noise,
                          flip_angle=robot.flip_angle,
                          unwrap_heading=robot.unwrap_heading)


def _husky_geometry_of(world):
    """The `HuskyGeometry` of a `BulletWorld` holding the Husky."""
    import pybullet

    g = world.geometry
    index = {j.name: k for k, j in enumerate(world.joints)}
    chassis = [world.masses[k + 1] for k in range(len(world.joints))
               if pybullet.getJointInfo(world.body, k,
                                        physicsClientId=world.client)[12]
               == b"base_link"]
    return HuskyGeometry(
        wheel_radius=g.wheel_radius, track_width=g.track_width,
        wheelbase=g.wheelbase,
        left_joints=tuple(index[n] for n in g.left),
        right_joints=tuple(index[n] for n in g.right),
        joint_signs=g.signs,
        chassis_mass=float(chassis[0]) if chassis else math.nan,
        total_mass=g.total_mass)


def husky_geometry(robot=None):
    """Return the Husky's geometry, read from its URDF by Bullet.

    Loads the robot in a short-lived headless client and reads the wheel
    joints (found as `mrac_control.twr.physics.robot_geometry` finds
    them), the wheel radius (the cylinders'), the track width and
    wheelbase (the wheel centres of the robot at rest at the origin) and
    the masses.

    Parameters
    ----------
    robot : HuskyOptions, optional
        Its `urdf` is read. Default ``HuskyOptions()``.

    Returns
    -------
    HuskyGeometry
        For ``husky/husky.urdf``: R 0.17775 m, track 0.5708 m,
        wheelbase 0.512 m, wheel joints 2-5, chassis 33.455 kg.

    Raises
    ------
    ValueError
        If the URDF cannot be loaded or its wheels not found.
    """
    robot = as_husky_options(robot)
    with BulletWorld(_husky_robot(robot), ground=False) as world:
        return _husky_geometry_of(world)


def as_husky_options(robot):
    if robot is None:
        return HuskyOptions()
    if not isinstance(robot, HuskyOptions):
        raise TypeError(f"robot: expected a HuskyOptions, got "
                        f"{type(robot).__name__}")
    return robot


def simulate_bullet(controller, trajectory, horizon=None, *, sample_time=None,
                    robot=None,
                    offset=(0.0, 0.0, 0.0), seed=0, discretization=None,
                    inner_loop=None, design_limits=None, time_limit=None):
    """Simulate the Bullet Husky tracking a trajectory, sampled.

    Robot A is the Husky, started at the trajectory's initial posture
    plus `offset` and left to settle on the ground for 0.25 s; the
    reference robot B follows the trajectory. At each sample
    :math:`t_k = k T_s`, k = 0, ..., N - 1, the controller reads the
    measured posture and the reference :math:`(x_b, y_b, \\psi_b, u_b,
    r_b)(t_k)` and returns :math:`(u_a, r_a)`; these are clipped to
    ``|u| <= robot.max_speed``, ``|r| <= robot.max_turn_rate``, turned
    into wheel speeds

    .. math::

        \\omega_{R,L} = \\frac{u \\pm b r / 2}{R}

    with the R and b read from the URDF, and held over the sample
    (``ceil(sample_time / robot.time_step)`` equal physics steps). One Bullet
    client per call, connected and disconnected here.

    Parameters
    ----------
    controller : str or TrackingController
        A key of `CONTROLLERS` (the sampled controller of the
        trajectory's scenario is built, see `trajectory_scenario`, with
        the robot's limits and `inner_loop`), or an object with
        ``step(t, measured_posture, reference)`` returning ``(u_a,
        r_a)``, stepped from its current state; a `TrackingController`
        with an inner loop is also given the measured body velocities
        (``measured_velocity``).
    trajectory : Trajectory
        The reference, e.g. ``circle(radius=4, speed=0.8)``.
    horizon : float, optional
        Horizon (s), >= `sample_time`; default the trajectory's
        duration. The samples run to the last multiple of `sample_time`
        not beyond `horizon`.
    sample_time : float, optional
        Sample time (s), > 0. Default the controller's ``sample_time``,
        else 0.02.
    robot : HuskyOptions, optional
        Limits, motor force, friction, noise. Default ``HuskyOptions()``.
    offset : sequence of 3 floats, optional
        Start offset of robot A from the trajectory's start (m, m, rad).
    seed : int, optional
        Seed (>= 0) of the measurement noise (`numpy.random.default_rng`).
        Bullet itself is deterministic: equal arguments give equal
        results, bit for bit.
    discretization : str, optional
        Rule of the sampled law of a named controller (default
        ``'euler'``).
    inner_loop : None, {'pi', 'adaptive'} or InnerLoop, optional
        An inner velocity loop for a named controller, closed on the
        Husky's measured body velocities (see
        `mrac_control.twr.control.inner_loop`). Default None.
    design_limits : None, bool or CommandLimits, optional
        The limits a named controller is built for: None (default) or
        True, the robot's (`CommandLimits` of ``robot.max_speed``,
        ``robot.max_turn_rate`` in its scenario, see
        `mrac_control.twr.models.limits`); a `CommandLimits` (e.g. with
        ``shield=True``); False, none (the commands are clipped at the
        robot all the same). Only for a named controller.
    time_limit : float, optional
        Limit (s) of the estimated computing time, as in
        `mrac_control.twr.physics.simulate_physics`. Default None: 600 s.

    Returns
    -------
    SimulationResponse
        At the samples: outputs `TRACKING_OUTPUTS` (``x_a, y_a, psi_a``
        the posture the controller read; ``x_e, y_e, psi_e`` the true
        error, heading continuous), `CONTROL_OUTPUTS` (``u_a, r_a`` the
        controller's commands, held from :math:`t_k`; the last sample
        repeats the one before) and `BULLET_OUTPUTS`; inputs ``u_b,
        r_b``; states the controller's, by block (``mrac_K1[0,0]``, ...)
        when it has `TrackingController.description`. ``engine`` is
        ``'bullet'``, ``scenario`` the run's scenario, ``divergence``
        the `mrac_control.DivergenceError` of a non-finite command
        (``reason='nonfinite'``, signal ``u_a`` or ``r_a``) or a demand
        beyond `DEMAND_BOUND` times the limits (``reason='bound'``,
        signal ``u_demand`` or ``r_demand``), which stopped the run
        there (the response ends at that sample), else None. Its
        ``info`` also holds ``flipped`` (bool), ``flip_time`` (s or
        None), ``controller``, ``geometry`` (`HuskyGeometry`),
        ``robot`` and ``trajectory``.

    Raises
    ------
    ValueError, TypeError
        For a bad controller, trajectory, horizon, sample_time or option, or a
        trajectory whose speed or turn rate is beyond the robot's
        limits; the message names the argument.

    Examples
    --------
    >>> from mrac_control import twr
    >>> from mrac_control.twr.bullet import simulate_bullet
    >>> run = simulate_bullet("kanayama", twr.circle(radius=4, speed=0.8),
    ...                       horizon=2.0)
    >>> run.info["flipped"]
    False
    """
    robot = as_husky_options(robot)
    return _simulate(controller, trajectory, horizon, _husky_robot(robot),
                     "bullet", sample_time, offset, seed,
                     _husky_options(robot), discretization,
                     inner_loop, design_limits,
                     info=lambda world: {"geometry": _husky_geometry_of(world),
                                         "robot": robot},
                     time_limit=time_limit)
