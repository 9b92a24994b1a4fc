"""One headless Bullet world holding Clearpath's Husky.

The mechanics of a physics-engine run, kept apart from the run itself
(`mrac_control.twr.bullet`): the robot's options, its geometry read from
the URDF of `pybullet_data`, and `HuskyWorld`, one physics client
(``p.DIRECT``) with a ground plane and the Husky, that drives the wheels
and reads the base's posture and body velocities. Importing this module
needs `pybullet`.
"""

import contextlib
import ctypes
import math
import os
import sys
import threading
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..._validation import as_positive_scalar


def _flush_c_stdout():
    """Flush the C library's stdout buffer (where Bullet prints)."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError, TypeError):    # no C library handle
        pass


#: One redirection of the process's stdout at a time (runs in threads).
_STDOUT_LOCK = threading.Lock()


@contextlib.contextmanager
def _quiet():
    """Silence Bullet's C-level prints (URDF warnings) on stdout."""
    with _STDOUT_LOCK:
        sys.stdout.flush()
        try:
            saved = os.dup(1)
        except OSError:                      # no stdout to silence
            yield
            return
        try:
            with open(os.devnull, "w") as null:
                os.dup2(null.fileno(), 1)
            yield
        finally:
            _flush_c_stdout()
            os.dup2(saved, 1)
            os.close(saved)


try:
    import pybullet
    import pybullet_data
except ImportError as exc:        # raised again by mrac_control.twr.bullet
    raise ImportError(
        'mrac_control.twr.bullet needs pybullet, the optional extra '
        '"bullet": pip install "mrac_control[bullet]"') from exc

__all__ = ["HuskyOptions", "HuskyGeometry", "HuskyWorld", "husky_geometry",
           "as_husky_options"]

#: Bullet's default physics step (s); a run uses it or the largest
#: divisor of the sample time below it.
BULLET_TIME_STEP = 1.0 / 240.0
#: Time the robot stands still on the plane before t = 0 (s).
SETTLE_TIME = 0.25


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


def _read_geometry(body, client):
    """Read the wheel joints and sizes of a robot standing at the origin."""
    wheels, chassis = [], None
    masses = [pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[0]]
    for j in range(pybullet.getNumJoints(body, physicsClientId=client)):
        info = pybullet.getJointInfo(body, j, physicsClientId=client)
        mass = pybullet.getDynamicsInfo(body, j, physicsClientId=client)[0]
        masses.append(mass)
        if info[12] == b"base_link":
            chassis = mass
        shapes = pybullet.getCollisionShapeData(body, j,
                                                physicsClientId=client)
        if (info[2] == pybullet.JOINT_REVOLUTE and shapes
                and shapes[0][2] == pybullet.GEOM_CYLINDER):
            where = pybullet.getLinkState(body, j, physicsClientId=client)[4]
            wheels.append((j, where, shapes[0][3][1], info[13]))
    if len(wheels) != 4 or chassis is None:
        raise ValueError(f"urdf: expected a chassis 'base_link' and four "
                         f"cylinder wheels on revolute joints, found "
                         f"{len(wheels)} wheels")
    left = sorted((w for w in wheels if w[1][1] > 0), key=lambda w: -w[1][0])
    right = sorted((w for w in wheels if w[1][1] < 0), key=lambda w: -w[1][0])
    if len(left) != 2 or len(right) != 2:
        raise ValueError("urdf: expected two wheels on each side")
    mean = lambda group, axis: float(np.mean([w[1][axis] for w in group]))
    front = [left[0], right[0]]
    rear = [left[1], right[1]]
    return HuskyGeometry(
        wheel_radius=float(np.mean([w[2] for w in wheels])),
        track_width=mean(left, 1) - mean(right, 1),
        wheelbase=mean(front, 0) - mean(rear, 0),
        left_joints=tuple(w[0] for w in left),
        right_joints=tuple(w[0] for w in right),
        # rolling forward (+x) is a spin about +y: the axis's y sign
        joint_signs=tuple(float(np.sign(w[3][1])) for w in left + right),
        chassis_mass=float(chassis), total_mass=float(sum(masses)))


def husky_geometry(robot=None):
    """Return the Husky's geometry, read from its URDF by Bullet.

    Loads the robot in a short-lived headless client and reads the wheel
    joints (revolute joints whose link collides as a cylinder), the wheel
    radius (the cylinders'), the track width and wheelbase (the wheel
    centres of the robot at rest at the origin) and the masses.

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
        If the URDF cannot be loaded or has not four cylinder wheels.
    """
    robot = as_husky_options(robot)
    with HuskyWorld(robot, ground=False) as world:
        return world.geometry


def as_husky_options(robot):
    if robot is None:
        return HuskyOptions()
    if not isinstance(robot, HuskyOptions):
        raise TypeError(f"robot: expected a HuskyOptions, got "
                        f"{type(robot).__name__}")
    return robot


class HuskyWorld:
    """A headless Bullet client with a ground plane and the Husky.

    A context manager: entering connects (``p.DIRECT``) and loads, leaving
    disconnects, so each run owns its client and runs can go on an
    executor. The settings are fixed for determinism (fixed time step,
    deterministic overlapping pairs, one solver configuration).

    Parameters
    ----------
    robot : HuskyOptions
        Friction, motor force and URDF.
    posture : sequence of 3 floats, optional
        Initial (x, y, yaw) of the base (m, m, rad). Default the origin.
    time_step : float, optional
        Physics step (s); default ``robot.time_step``.
    ground : bool, optional
        Load the ground plane (default True).
    """

    def __init__(self, robot, posture=(0.0, 0.0, 0.0), time_step=None,
                 ground=True):
        self.robot = robot
        self.posture = tuple(float(v) for v in posture)
        self.time_step = robot.time_step if time_step is None else time_step
        self.ground = ground
        self.client = None

    def __enter__(self):
        self.client = pybullet.connect(pybullet.DIRECT)
        try:
            self._load()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        """Disconnect the client (once)."""
        if self.client is not None:
            pybullet.disconnect(physicsClientId=self.client)
            self.client = None

    def _load(self):
        c = self.client
        pybullet.resetSimulation(physicsClientId=c)
        pybullet.setPhysicsEngineParameter(
            fixedTimeStep=self.time_step, numSubSteps=0,
            deterministicOverlappingPairs=1, numSolverIterations=50,
            physicsClientId=c)
        pybullet.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(),
                                         physicsClientId=c)
        if self.ground:
            pybullet.loadURDF("plane.urdf", physicsClientId=c)
        try:
            with _quiet():
                self.body = pybullet.loadURDF(
                    self.robot.urdf, [0.0, 0.0, 0.0],
                    flags=pybullet.URDF_USE_IMPLICIT_CYLINDER,
                    physicsClientId=c)
        except pybullet.error as exc:
            raise ValueError(f"urdf: cannot load {self.robot.urdf!r} "
                             f"({exc})") from None
        self.geometry = _read_geometry(self.body, c)
        x, y, yaw = self.posture
        pybullet.resetBasePositionAndOrientation(
            self.body, [x, y, 0.0],
            pybullet.getQuaternionFromEuler([0.0, 0.0, yaw]),
            physicsClientId=c)
        g = self.geometry
        self._joints = list(g.left_joints + g.right_joints)
        for j in self._joints:
            pybullet.changeDynamics(self.body, j,
                                    lateralFriction=self.robot.friction,
                                    physicsClientId=c)
        self.drive(0.0, 0.0)
        self.step(int(round(SETTLE_TIME / self.time_step)))

    def drive(self, w_R, w_L):
        """Command the wheel speeds (rad/s), right and left.

        Parameters
        ----------
        w_R, w_L : float
            Wheel speeds; each motor tracks its own with a torque of at
            most ``robot.motor_force`` (Bullet's velocity control).
        """
        speeds = [w_L, w_L, w_R, w_R]
        pybullet.setJointMotorControlArray(
            self.body, self._joints, pybullet.VELOCITY_CONTROL,
            targetVelocities=[s * w for s, w in
                              zip(self.geometry.joint_signs, speeds)],
            forces=[self.robot.motor_force] * 4, physicsClientId=self.client)

    def step(self, count=1):
        """Advance the physics by `count` time steps.

        Parameters
        ----------
        count : int, optional
            Number of steps (default 1).
        """
        for _ in range(count):
            pybullet.stepSimulation(physicsClientId=self.client)

    def state(self):
        """Return the base's posture, body velocities, tilt and wheels.

        Returns
        -------
        ndarray
            ``(x, y, yaw, u, r, tilt, w_R, w_L)``: yaw wrapped to (-pi,
            pi] as Bullet reports it; u, r the forward and yaw velocities
            in the body frame; tilt the angle of the body's z axis from
            the vertical (rad); the wheel speeds the mean of each side.
        """
        c = self.client
        position, orientation = pybullet.getBasePositionAndOrientation(
            self.body, physicsClientId=c)
        linear, angular = pybullet.getBaseVelocity(self.body,
                                                   physicsClientId=c)
        rotation = np.reshape(pybullet.getMatrixFromQuaternion(orientation),
                              (3, 3))
        u = float(rotation[:, 0] @ linear)      # R^T v, x component
        r = float(rotation[:, 2] @ angular)     # R^T omega, z component
        yaw = pybullet.getEulerFromQuaternion(orientation)[2]
        tilt = math.acos(min(1.0, max(-1.0, rotation[2, 2])))
        joints = pybullet.getJointStates(self.body, self._joints,
                                         physicsClientId=c)
        speeds = [s * j[1] for s, j in zip(self.geometry.joint_signs, joints)]
        return np.array([position[0], position[1], yaw, u, r, tilt,
                         0.5 * (speeds[2] + speeds[3]),
                         0.5 * (speeds[0] + speeds[1])])
