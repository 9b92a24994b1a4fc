"""The drive of a robot, found from its joints (engine-independent).

An engine's world reads the model's joints into `JointInfo` records (in
the base frame, the robot at rest at the origin); `find_drive` picks the
driven wheels out of them, or checks the ones a `Robot` names, and
resolves the geometry and limits into a `DriveGeometry`. A refusal says
what it found and what it expected.
"""

import math
from typing import NamedTuple

import numpy as np

from .robot import Robot

__all__ = ["JointInfo", "DriveGeometry", "find_drive", "JOINT_KINDS",
           "WHEEL_AXIS_MIN"]

#: The kinds of joint a world reports.
JOINT_KINDS = ("hinge", "slide", "ball", "free", "fixed")
#: A wheel spins about the base's y axis: |axis . y| above this.
WHEEL_AXIS_MIN = 0.9


class JointInfo(NamedTuple):
    """One joint of a model, as an engine reads it.

    Parameters
    ----------
    name : str
        The joint's name in the model.
    kind : {'hinge', 'slide', 'ball', 'free', 'fixed'}
        Its type (a URDF ``revolute`` or ``continuous`` joint is a
        hinge, ``prismatic`` a slide).
    parent_is_base : bool
        Whether its parent link is the robot's base: the root link or a
        link welded to it by fixed joints.
    axis : ndarray
        Unit vector (3,) of its axis in the base frame, the robot at rest.
    position : ndarray
        (3,) its anchor in the base frame (a wheel's centre).
    radius : float or None
        Radius of the child link's collision cylinder or sphere (m), None
        if it has neither.
    velocity_limit : float or None
        Velocity limit (rad/s) of the model, None (or inf) if absent.
    effort_limit : float or None
        Effort limit (N m) of the model, None if absent.
    """

    name: str
    kind: str
    parent_is_base: bool
    axis: np.ndarray
    position: np.ndarray
    radius: float = None
    velocity_limit: float = None
    effort_limit: float = None


class DriveGeometry(NamedTuple):
    """The resolved drive of a robot: wheels, sizes, limits and masses.

    Parameters
    ----------
    wheel_radius : float
        Wheel radius R (m).
    track_width : float
        Track b (m), the left wheels' mean y minus the right ones'.
    wheelbase : float
        Largest minus smallest x of the driven wheels (m), 0 for two.
    left, right : tuple of str
        Driven wheel joints on each side, front first.
    signs : tuple of float
        For ``left + right``: +1 where a positive joint speed rolls the
        robot forward, else -1.
    max_speed : float
        Forward-speed limit (m/s).
    max_turn_rate : float
        Turn-rate limit (rad/s).
    motor_torque : float
        Torque limit of each wheel's velocity servo (N m).
    total_mass : float
        Mass of the whole robot (kg), payload included (filled by the
        world; NaN from `find_drive`).
    base_mass : float
        Mass of the base (kg), the root link and the links welded to it,
        payload included (filled by the world; NaN from `find_drive`).
    """

    wheel_radius: float
    track_width: float
    wheelbase: float
    left: tuple
    right: tuple
    signs: tuple
    max_speed: float
    max_turn_rate: float
    motor_torque: float
    total_mass: float = math.nan
    base_mass: float = math.nan

    @property
    def wheels(self):
        """All driven wheel joints, ``left + right``."""
        return self.left + self.right

    @property
    def max_acceleration(self):
        """The drive's largest forward acceleration (m/s^2), from its motors.

        The wheel servos' torque at the rims over the robot's mass,
        :math:`n \\tau / (R M)` (n driven wheels): what the motors can
        give. The grip may give less (a robot with weight on a caster,
        heavy wheels, low friction); NaN while `total_mass` is unknown.
        """
        return (len(self.wheels) * self.motor_torque
                / (self.wheel_radius * self.total_mass))


def _describe(joint):
    axis = ", ".join(f"{v:.3g}" for v in joint.axis)
    where = "base" if joint.parent_is_base else "not the base"
    return (f"{joint.name!r} ({joint.kind}, axis ({axis}), parent "
            f"{where}, radius {joint.radius})")


def _is_wheel(joint):
    return (joint.kind == "hinge" and joint.parent_is_base
            and abs(joint.axis[1]) > WHEEL_AXIS_MIN
            and joint.radius is not None)


def _detected(joints):
    """The left and right driven wheels, by the detection rule."""
    wheels = [j for j in joints if _is_wheel(j)]
    left = [j for j in wheels if j.position[1] > 0]
    right = [j for j in wheels if j.position[1] < 0]
    if not left and not right:
        found = "; ".join(_describe(j) for j in joints) or "no joints"
        raise ValueError(
            f"robot: no driven wheels found; expected hinge joints on the "
            f"base spinning about its y axis (|axis . y| > "
            f"{WHEEL_AXIS_MIN}) with a cylinder or sphere collision shape; "
            f"found {found}. Name them with Robot(left_wheels=..., "
            f"right_wheels=...)")
    if not left or not right:
        side, other = ("left", "right") if left else ("right", "left")
        names = [j.name for j in left or right]
        raise ValueError(
            f"robot: wheels found on the {side} only ({names}, y "
            f"{'>' if left else '<'} 0); expected at least one on each "
            f"side (left y > 0, right y < 0); none on the {other}")
    return left, right


def _named(joints, robot):
    """The joints the robot names, checked."""
    by_name = {j.name: j for j in joints}
    sides = []
    for side in ("left_wheels", "right_wheels"):
        chosen = []
        for name in getattr(robot, side):
            if name not in by_name:
                raise ValueError(f"{side}: no joint {name!r} in the model; "
                                 f"its joints are {sorted(by_name)}")
            joint = by_name[name]
            if joint.kind != "hinge":
                raise ValueError(f"{side}: joint {name!r} is a {joint.kind} "
                                 f"joint, not a hinge")
            if abs(joint.axis[1]) <= WHEEL_AXIS_MIN:
                axis = ", ".join(f"{v:.3g}" for v in joint.axis)
                raise ValueError(
                    f"{side}: joint {name!r} spins about ({axis}) in the "
                    f"base frame; expected an axis along y (|axis . y| > "
                    f"{WHEEL_AXIS_MIN}): the base's x axis must point "
                    f"forward")
            chosen.append(joint)
        sides.append(chosen)
    return sides


def _radius(wheels, robot):
    if robot.wheel_radius is not None:
        return robot.wheel_radius
    missing = [j.name for j in wheels if j.radius is None]
    if missing:
        raise ValueError(f"wheel_radius: the model gives no cylinder or "
                         f"sphere collision shape for the wheel joints "
                         f"{missing}; give Robot(wheel_radius=...)")
    return float(np.mean([j.radius for j in wheels]))


def _model_limit(wheels, field):
    """The smallest finite positive limit of the wheels, or None."""
    values = [getattr(j, field) for j in wheels]
    if any(v is None or not math.isfinite(v) or v <= 0 for v in values):
        return None
    return float(min(values))


def _limits(wheels, robot, R, b):
    """max_speed, max_turn_rate, motor_torque: the robot's or the model's."""
    w_max = _model_limit(wheels, "velocity_limit")
    if robot.max_speed is not None:
        max_speed = robot.max_speed
    elif w_max is not None:
        max_speed = R * w_max
    else:
        raise ValueError("max_speed: the model gives no velocity limit for "
                         "its wheel joints; give Robot(max_speed=...)")
    if robot.max_turn_rate is not None:
        turn = robot.max_turn_rate
    else:   # in place at the wheel speed limit
        turn = 2.0 * (R * w_max if w_max is not None else max_speed) / b
    torque = robot.motor_torque
    if torque is None:
        torque = _model_limit(wheels, "effort_limit")
        if torque is None:
            raise ValueError("motor_torque: the model gives no effort limit "
                             "for its wheel joints; give "
                             "Robot(motor_torque=...)")
    return float(max_speed), float(turn), float(torque)


def find_drive(joints, robot):
    """Find a robot's driven wheels and resolve its geometry and limits.

    Driven wheels are the hinge joints on the base spinning about its y
    axis (:math:`|a \\cdot y| > 0.9`) whose link collides as a cylinder
    or sphere; those at y > 0 are the left ones. Wheels the robot names
    replace the detection. R is the wheels' mean radius, b the left
    wheels' mean y minus the right ones'; a value the robot gives wins.

    Parameters
    ----------
    joints : sequence of JointInfo
        The model's joints, in the base frame at rest.
    robot : Robot
        The description (named wheels, sizes, limits).

    Returns
    -------
    DriveGeometry
        With the masses NaN (a world fills them).

    Raises
    ------
    ValueError
        If no wheels are found, or on one side only; if a named joint is
        unknown, not a hinge or not spinning about y; if the track is not
        positive; or if a radius, velocity limit or torque limit is given
        neither by the model nor by the robot. The message says what was
        found and what was expected.
    TypeError
        If `robot` is not a `Robot`.
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot: expected a Robot, got "
                        f"{type(robot).__name__}")
    joints = list(joints)
    if robot.left_wheels is None:
        left, right = _detected(joints)
    else:
        left, right = _named(joints, robot)
    front_first = lambda side: sorted(side, key=lambda j: -j.position[0])
    left, right = front_first(left), front_first(right)
    wheels = left + right
    R = _radius(wheels, robot)
    b = robot.track_width
    if b is None:
        b = float(np.mean([j.position[1] for j in left])
                  - np.mean([j.position[1] for j in right]))
        if not b > 0:
            raise ValueError(
                f"track_width: the left wheels {[j.name for j in left]} "
                f"are not to the left (+y) of the right wheels "
                f"{[j.name for j in right]} (track {b:.4g} m); expected a "
                f"positive track")
    x = [j.position[0] for j in wheels]
    max_speed, max_turn_rate, motor_torque = _limits(wheels, robot, R, b)
    return DriveGeometry(
        wheel_radius=R, track_width=b, wheelbase=float(max(x) - min(x)),
        left=tuple(j.name for j in left), right=tuple(j.name for j in right),
        # rolling forward (+x) is a spin about +y
        signs=tuple(float(np.sign(j.axis[1])) for j in wheels),
        max_speed=max_speed, max_turn_rate=max_turn_rate,
        motor_torque=motor_torque)
