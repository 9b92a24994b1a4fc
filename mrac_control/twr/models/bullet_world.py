"""The Bullet Husky's options and geometry, over the physics layer.

The Husky of `mrac_control.twr.bullet`, kept as it was: `HuskyOptions`
(limits, motor, friction, physics step, noise, URDF) and `HuskyGeometry`
(with joint indices and the chassis' mass), both read through
`mrac_control.twr.physics`, where the Husky is one `Robot` among others
(`mrac_control.twr.physics.husky`). Importing this module needs
`pybullet`.
"""

import math
from dataclasses import dataclass
from typing import NamedTuple

from ..._validation import as_positive_scalar
from ..physics.engines import engine_world
from ..physics.robot import Robot, model_path
from ..physics.run import PhysicsOptions

BulletWorld = engine_world("bullet")     # ImportError naming the extra

__all__ = ["HuskyOptions", "HuskyGeometry", "husky_geometry",
           "as_husky_options", "husky_robot", "husky_physics_options",
           "husky_geometry_of"]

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


def husky_robot(robot):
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


def husky_physics_options(robot):
    """The physics layer's `PhysicsOptions` of a `HuskyOptions`."""
    return PhysicsOptions(time_step=robot.time_step,
                          position_noise=robot.position_noise,
                          heading_noise=robot.heading_noise,
                          flip_angle=robot.flip_angle,
                          unwrap_heading=robot.unwrap_heading)


def husky_geometry_of(world):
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
    with BulletWorld(husky_robot(robot), ground=False) as world:
        return husky_geometry_of(world)


def as_husky_options(robot):
    if robot is None:
        return HuskyOptions()
    if not isinstance(robot, HuskyOptions):
        raise TypeError(f"robot: expected a HuskyOptions, got "
                        f"{type(robot).__name__}")
    return robot
