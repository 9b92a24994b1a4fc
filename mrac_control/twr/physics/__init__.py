"""Any differential-drive robot on a physics engine.

A `Robot` describes the robot: its model file (URDF, or MJCF for
MuJoCo) and what the model does not say (wheels, sizes, limits, the
tracked point); `robot_geometry` shows the drive an engine reads from
it; `simulate_physics` runs a controller (a name, a
`TrackingController` or a `HeldCommand`) on it in an engine's world,
one of `PHYSICS_ENGINES`, each an optional extra (`engine_available`
says whether it is installed), with the run's `PhysicsOptions`, and
returns the signals of `mrac_control.twr.simulate` and the physics
ones. `husky` and `caster_robot` are the shipped robots. Importing this
package needs no engine.
"""

from .detect import DriveGeometry as DriveGeometry
from .engines import PHYSICS_ENGINES as PHYSICS_ENGINES
from .engines import engine_available as engine_available
from .engines import robot_geometry as robot_geometry
from .robot import Robot as Robot
from .robot import caster_robot as caster_robot
from .robot import husky as husky
from .run import HeldCommand as HeldCommand
from .run import PhysicsOptions as PhysicsOptions
from .run import simulate_physics as simulate_physics

__all__ = ["Robot", "husky", "caster_robot", "DriveGeometry",
           "robot_geometry", "simulate_physics", "PhysicsOptions",
           "HeldCommand", "PHYSICS_ENGINES", "engine_available"]
