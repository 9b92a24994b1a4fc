"""A differential-drive robot for physics runs, as a description.

`Robot` names the model file (URDF or MJCF) and, where the model cannot
say it or says it otherwise, the driven wheels, their radius and track,
the limits, the motor and the tracked point. Anything left as None is
read from the model by `mrac_control.twr.physics.find_drive`. The
shipped descriptions are `husky` (Clearpath's Husky of `pybullet_data`)
and `caster_robot` (two driven wheels and a passive caster, shipped
with the package).
"""

import dataclasses
import os
import pathlib
from dataclasses import dataclass

from ..._validation import as_positive_scalar

__all__ = ["Robot", "husky", "caster_robot", "model_path",
           "TRACKED_POINTS"]

#: The points of the base a run can track: the base link's frame origin,
#: or the whole robot's centre of mass.
TRACKED_POINTS = ("origin", "com")

#: Folder of the model files shipped with the package.
MODELS = pathlib.Path(__file__).resolve().parent / "models"


@dataclass(frozen=True)
class Robot:
    """A differential-drive robot for physics runs: a description, not code.

    Parameters
    ----------
    model : str or os.PathLike
        The model file: a URDF (``.urdf``) or an MJCF (``.xml``). A
        relative path that does not exist as given is looked up in the
        package's own models, then in `pybullet_data` (e.g.
        ``'husky/husky.urdf'``).
    left_wheels, right_wheels : sequence of str, optional
        Names of the driven wheel joints on the left (+y) and on the
        right, given together; default None: detected, the hinge joints
        on the base spinning about its y axis with a cylinder or sphere
        collision shape.
    wheel_radius : float, optional
        Wheel radius R (m), > 0; default the wheels' collision shapes'.
    track_width : float, optional
        Track b (m), > 0; default the mean y of the left wheels minus
        that of the right ones.
    max_speed : float, optional
        Forward-speed limit (m/s), > 0; default R times the wheel joints'
        velocity limit in the model.
    max_turn_rate : float, optional
        Turn-rate limit (rad/s), > 0; default :math:`2 R \\omega_{max} /
        b`, the turn in place at the wheel speed limit.
    motor_torque : float, optional
        Torque limit of each wheel's velocity servo (N m), > 0; default
        the wheel joints' effort limit in the model.
    friction : float, optional
        Wheel-ground Coulomb friction coefficient, > 0; default 1.0.
    payload : float, optional
        Mass added to the base (kg), >= 0, at the centre of mass of its
        heaviest link (its inertia scaled with its mass). Default 0.
    tracked_point : {'origin', 'com'}, optional
        The point whose posture and velocities a run reports and tracks:
        the base link's frame origin (default) or the whole robot's
        centre of mass.
    name : str, optional
        A label for tables (default the model's file name without its
        suffix).

    Raises
    ------
    ValueError, TypeError
        For a value of the wrong type or out of range; the message names
        the field.
    """

    model: str
    left_wheels: tuple = None
    right_wheels: tuple = None
    wheel_radius: float = None
    track_width: float = None
    max_speed: float = None
    max_turn_rate: float = None
    motor_torque: float = None
    friction: float = None
    payload: float = 0.0
    tracked_point: str = "origin"
    name: str = ""

    def __post_init__(self):
        if isinstance(self.model, os.PathLike):
            self._set("model", os.fspath(self.model))
        if not isinstance(self.model, str) or not self.model:
            raise TypeError(f"model: expected the path of a URDF or MJCF "
                            f"file, got {self.model!r}")
        for side in ("left_wheels", "right_wheels"):
            self._set(side, _as_names(getattr(self, side), side))
        if (self.left_wheels is None) != (self.right_wheels is None):
            raise ValueError("left_wheels: give left_wheels and right_wheels "
                             "together, or neither (detected)")
        for field in ("wheel_radius", "track_width", "max_speed",
                      "max_turn_rate", "motor_torque", "friction"):
            value = getattr(self, field)
            if value is not None:
                self._set(field, as_positive_scalar(value, field))
        self._set("payload", as_positive_scalar(self.payload, "payload",
                                                allow_zero=True))
        if self.tracked_point not in TRACKED_POINTS:
            raise ValueError(f"tracked_point: expected one of "
                             f"{list(TRACKED_POINTS)}, got "
                             f"{self.tracked_point!r}")
        if not isinstance(self.name, str):
            raise TypeError(f"name: expected a str, got "
                            f"{type(self.name).__name__}")
        if not self.name:
            self._set("name", pathlib.Path(self.model).stem)

    def _set(self, field, value):
        object.__setattr__(self, field, value)

    def replace(self, **changes):
        """Return a copy with some fields changed (checked again).

        Parameters
        ----------
        **changes
            Fields and their new values, e.g. ``payload=40.0``.

        Returns
        -------
        Robot
            The changed description.
        """
        return dataclasses.replace(self, **changes)


def _as_names(value, name):
    """A tuple of joint names, or None."""
    if value is None:
        return None
    if isinstance(value, str):
        value = (value,)
    try:
        names = tuple(value)
    except TypeError:
        raise TypeError(f"{name}: expected a sequence of joint names, got "
                        f"{type(value).__name__}") from None
    if not names or not all(isinstance(n, str) and n for n in names):
        raise ValueError(f"{name}: expected one or more joint names "
                         f"(non-empty str), got {value!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"{name}: a joint is named twice in {names}")
    return names


def husky():
    """Return Clearpath's Husky of `pybullet_data`, as a `Robot`.

    A four-wheel skid steer of 50 kg (R 0.17775 m, track 0.5708 m,
    wheelbase 0.512 m) whose URDF gives no joint limits: the limits are
    Clearpath's (1.0 m/s, 2.0 rad/s), the motor torque 50 N m.

    Returns
    -------
    Robot
        Its description: ``husky/husky.urdf`` with Clearpath's limits.
    """
    return Robot("husky/husky.urdf", max_speed=1.0, max_turn_rate=2.0,
                 motor_torque=50.0, friction=1.0, name="husky")


def caster_robot():
    """Return the package's two-wheel robot with a caster, as a `Robot`.

    Two driven wheels (R 0.1 m, track 0.4 m) and a passive swivel caster
    at the rear, about 6 kg; its limits are its URDF's own (wheel speed
    10 rad/s, so 1 m/s and 5 rad/s; 2 N m per wheel).

    Returns
    -------
    Robot
        Its description: ``caster_robot.urdf``, all else from the model.
    """
    return Robot("caster_robot.urdf", name="caster_robot")


def model_path(robot):
    """Return the absolute path of a robot's model file.

    A path that exists as given is taken; a relative one is looked up in
    the package's models, then in `pybullet_data` when it is installed.

    Parameters
    ----------
    robot : Robot or str
        The robot, or its `model`.

    Returns
    -------
    str
        The file's absolute path.

    Raises
    ------
    ValueError
        If the file is found nowhere (the message lists where it looked).
    """
    model = robot.model if isinstance(robot, Robot) else os.fspath(robot)
    path = pathlib.Path(model)
    places = [path] if path.is_absolute() else [path, MODELS / path]
    if not path.is_absolute():
        try:
            import pybullet_data
        except ImportError:
            pass
        else:
            places.append(pathlib.Path(pybullet_data.getDataPath()) / path)
    for place in places:
        if place.is_file():
            return str(place.resolve())
    raise ValueError(f"model: no file {model!r}; looked in "
                     f"{[str(p.parent.resolve()) for p in places]}")
