"""Any differential-drive robot on a physics engine.

A `Robot` describes the robot (its model file, and what the model does
not say: wheels, sizes, limits, the tracked point); `find_drive` reads
its drive from the model's joints; `simulate_physics` runs a controller
on it in an engine's world (``'bullet'`` or ``'mujoco'``, each an
optional extra) and returns the signals of a Bullet run. `husky` and
`caster_robot` are the shipped robots. Importing this package needs no
engine.
"""

from .detect import DriveGeometry as DriveGeometry
from .detect import find_drive as find_drive
from .robot import Robot as Robot
from .robot import caster_robot as caster_robot
from .robot import husky as husky

__all__ = ["Robot", "husky", "caster_robot", "find_drive", "DriveGeometry"]
