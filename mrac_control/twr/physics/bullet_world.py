"""A headless Bullet world holding any differential-drive robot.

`BulletWorld` is one physics client (``p.DIRECT``) with a ground plane
and a robot loaded from its URDF: it reads the model's joints into
`JointInfo` records, finds the drive (`find_drive`), drives the wheels
with velocity servos and reports the tracked point's posture and body
velocities. The world protocol it implements is shared with the MuJoCo
world. Importing this module needs `pybullet`.

Mass rule: a URDF link without ``<inertial>`` weighs 1 kg (Bullet's
rule); the base is the root link and the links welded to it by fixed
joints, and a payload is added to the heaviest of those, at its centre
of mass, its inertia scaled with its mass.
"""

import contextlib
import ctypes
import math
import os
import sys
import threading

import numpy as np

from .detect import JointInfo, find_drive
from .robot import Robot, model_path

try:
    import pybullet
    import pybullet_data
except ImportError as exc:        # engines.py names the extra
    raise ImportError(
        'the Bullet engine needs pybullet, the optional extra "bullet": '
        'pip install "mrac_control[bullet]" (from the index) or '
        'pip install ".[bullet]" (from a clone)') from exc

__all__ = ["BulletWorld", "SETTLE_TIME"]

#: Time the robot stands still on the plane before t = 0 (s).
SETTLE_TIME = 0.25
#: A model reaching further than this below the ground at its own
#: origin is lifted until it does not (m).
SPAWN_TOLERANCE = 0.005

_IDENTITY = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
_KINDS = {pybullet.JOINT_REVOLUTE: "hinge", pybullet.JOINT_PRISMATIC: "slide",
          pybullet.JOINT_SPHERICAL: "ball", pybullet.JOINT_PLANAR: "free",
          pybullet.JOINT_FIXED: "fixed"}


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


def _matrix(quaternion):
    return np.reshape(pybullet.getMatrixFromQuaternion(quaternion), (3, 3))


def _limit(value):
    """A URDF limit as Bullet reports it: 0 when absent."""
    return float(value) if value > 0 else None


class BulletWorld:
    """A headless Bullet client with a ground plane and one robot.

    A context manager: entering connects (``p.DIRECT``), loads the ground
    and the robot at `posture` and lets it settle for `SETTLE_TIME`;
    leaving disconnects, so each run owns its client and runs can go on
    an executor. The settings are fixed for determinism (fixed time
    step, deterministic overlapping pairs, 50 solver iterations).

    Parameters
    ----------
    robot : Robot
        The description; its `model` must be a URDF.
    posture : sequence of 3 floats, optional
        Initial (x, y, yaw) of the tracked point (m, m, rad). Default the
        origin.
    time_step : float, optional
        Physics step (s), > 0; default `DEFAULT_TIME_STEP`.
    ground : bool, optional
        Load the ground plane (default True).

    Attributes
    ----------
    geometry : DriveGeometry
        The drive, with the masses (payload included).
    joints : list of JointInfo
        The model's joints, in the base frame at rest.
    masses : list of float
        Masses (kg) of the root link, then of each joint's child link,
        payload included.
    time_step : float
        The physics step in use (s).
    """

    #: Bullet's default physics step (s).
    DEFAULT_TIME_STEP = 1.0 / 240.0

    def __init__(self, robot, posture=(0.0, 0.0, 0.0), time_step=None,
                 ground=True):
        if not isinstance(robot, Robot):
            raise TypeError(f"robot: expected a Robot, got "
                            f"{type(robot).__name__}")
        self.robot = robot
        self.posture = tuple(float(v) for v in posture)
        self.time_step = (self.DEFAULT_TIME_STEP if time_step is None
                          else float(time_step))
        self.ground = ground
        self.client = None

    def __enter__(self):
        path = model_path(self.robot)
        if not path.lower().endswith(".urdf"):
            raise ValueError(f"model: the Bullet engine loads URDF files "
                             f"(.urdf), got {self.robot.model!r}")
        self.client = pybullet.connect(pybullet.DIRECT)
        try:
            self._load(path)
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

    def _call(self, function, *args, **kwargs):
        return function(*args, physicsClientId=self.client, **kwargs)

    def _load(self, path):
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
                    path, [0.0, 0.0, 0.0],
                    flags=pybullet.URDF_USE_IMPLICIT_CYLINDER,
                    physicsClientId=c)
        except pybullet.error as exc:
            raise ValueError(f"model: cannot load {self.robot.model!r} "
                             f"({exc})") from None
        self._read_joints()
        self._add_payload()
        self.geometry = find_drive(self.joints, self.robot)._replace(
            total_mass=float(sum(self.masses)),
            base_mass=float(sum(self.masses[k + 1] for k in self._base)))
        index = {j.name: k for k, j in enumerate(self.joints)}
        self._wheels = [index[name] for name in self.geometry.wheels]
        self._place()
        friction = 1.0 if self.robot.friction is None else self.robot.friction
        self.set_friction(friction)
        passive = [k for k, j in enumerate(self.joints)
                   if j.kind != "fixed" and k not in self._wheels]
        for k in passive:       # a URDF joint has a velocity motor by default
            self._call(pybullet.setJointMotorControl2, self.body, k,
                       pybullet.VELOCITY_CONTROL, targetVelocity=0.0,
                       force=0.0)
        self.drive(0.0, 0.0)
        self.step(int(round(SETTLE_TIME / self.time_step)))

    def _read_joints(self):
        """JointInfo of every joint, the masses and the base's links."""
        body = self.body
        inertial = self._call(pybullet.getDynamicsInfo, body, -1)[3:5]
        # the base link's frame from its centre-of-mass frame
        com = self._call(pybullet.getBasePositionAndOrientation, body)
        origin = pybullet.multiplyTransforms(
            *com, *pybullet.invertTransform(*inertial))
        rotation, o = _matrix(origin[1]), np.array(origin[0])
        self._inertial = inertial
        self.masses = [self._call(pybullet.getDynamicsInfo, body, -1)[0]]
        self._base, self.joints = set(), []
        for j in range(self._call(pybullet.getNumJoints, body)):
            info = self._call(pybullet.getJointInfo, body, j)
            self.masses.append(self._call(pybullet.getDynamicsInfo, body,
                                           j)[0])
            kind = _KINDS[info[2]]
            on_base = info[16] == -1 or info[16] in self._base
            if kind == "fixed" and on_base:
                self._base.add(j)
            link = self._call(pybullet.getLinkState, body, j)
            shapes = self._call(pybullet.getCollisionShapeData, body, j)
            radius = None
            if shapes and shapes[0][2] == pybullet.GEOM_CYLINDER:
                radius = shapes[0][3][1]
            elif shapes and shapes[0][2] == pybullet.GEOM_SPHERE:
                radius = shapes[0][3][0]
            axis = rotation.T @ (_matrix(link[5]) @ np.array(info[13]))
            norm = np.linalg.norm(axis)
            self.joints.append(JointInfo(
                name=info[1].decode(), kind=kind, parent_is_base=on_base,
                axis=axis / norm if norm > 0 else axis,
                position=rotation.T @ (np.array(link[4]) - o),
                radius=None if radius is None else float(radius),
                velocity_limit=_limit(info[11]),
                effort_limit=_limit(info[10])))
        self._base.add(-1)

    def _add_payload(self):
        payload = self.robot.payload
        if payload == 0.0:
            return
        link = max(self._base, key=lambda k: self.masses[k + 1])
        mass = self.masses[link + 1]
        inertia = self._call(pybullet.getDynamicsInfo, self.body, link)[2]
        scale = (mass + payload) / mass
        self._call(pybullet.changeDynamics, self.body, link,
                   mass=mass + payload,
                   localInertiaDiagonal=[scale * i for i in inertia])
        self.masses[link + 1] = mass + payload

    def _place(self):
        """Lift the model onto the ground, put the tracked point at posture."""
        lowest = min((self._call(pybullet.getAABB, self.body, k)[0][2]
                      for k in range(-1, len(self.joints))
                      if self._call(pybullet.getCollisionShapeData,
                                    self.body, k)), default=0.0)
        lift = -lowest if lowest < -SPAWN_TOLERANCE else 0.0
        x, y, yaw = self.posture
        if self.robot.tracked_point == "com":    # the origin, moved back
            position, _ = self._com()
            dx, dy, _ = position - self._origin()[0]
            x -= math.cos(yaw) * dx - math.sin(yaw) * dy
            y -= math.sin(yaw) * dx + math.cos(yaw) * dy
        frame = ([x, y, lift], pybullet.getQuaternionFromEuler([0.0, 0.0,
                                                                yaw]))
        if self._inertial != _IDENTITY:
            frame = pybullet.multiplyTransforms(*frame, *self._inertial)
        self._call(pybullet.resetBasePositionAndOrientation, self.body,
                   *frame)

    def _origin(self):
        """The base link frame: position, orientation, velocity, spin."""
        position, orientation = self._call(
            pybullet.getBasePositionAndOrientation, self.body)
        linear, angular = self._call(pybullet.getBaseVelocity, self.body)
        linear, angular = np.array(linear), np.array(angular)
        if self._inertial != _IDENTITY:      # Bullet's base is its COM
            com = np.array(position)
            position, orientation = pybullet.multiplyTransforms(
                position, orientation,
                *pybullet.invertTransform(*self._inertial))
            (a, b, c), (d, e, f) = angular, np.array(position) - com
            linear = linear + (b * f - c * e, c * d - a * f, a * e - b * d)
        return np.array(position), orientation, linear, angular

    def _com(self):
        """Position and velocity of the whole robot's centre of mass."""
        position, _ = self._call(pybullet.getBasePositionAndOrientation,
                                 self.body)
        linear, _ = self._call(pybullet.getBaseVelocity, self.body)
        points, speeds = [position], [linear]
        if self.joints:
            for link in self._call(pybullet.getLinkStates, self.body,
                                   range(len(self.joints)),
                                   computeLinkVelocity=1,
                                   computeForwardKinematics=1):
                points.append(link[0])
                speeds.append(link[6])
        m = np.array(self.masses) / sum(self.masses)
        return m @ np.array(points), m @ np.array(speeds)

    def drive(self, w_R, w_L):
        """Command the wheel speeds (rad/s), right and left.

        Parameters
        ----------
        w_R, w_L : float
            Wheel speeds, positive rolling forward, for every driven
            wheel on each side; each servo tracks its own with a torque
            of at most ``geometry.motor_torque`` (Bullet's velocity
            control).
        """
        g = self.geometry
        speeds = [w_L] * len(g.left) + [w_R] * len(g.right)
        self._call(pybullet.setJointMotorControlArray, self.body,
                   self._wheels, pybullet.VELOCITY_CONTROL,
                   targetVelocities=[s * w for s, w in zip(g.signs, speeds)],
                   forces=[g.motor_torque] * len(speeds))

    def step(self, count=1):
        """Advance the physics by `count` time steps.

        Parameters
        ----------
        count : int, optional
            Number of steps (default 1).
        """
        for _ in range(count):
            pybullet.stepSimulation(physicsClientId=self.client)

    def set_friction(self, friction):
        """Set the wheel-ground friction coefficient of the driven wheels.

        Parameters
        ----------
        friction : float
            Lateral (Coulomb) friction coefficient, > 0; Bullet multiplies
            it by the ground's (1.0).
        """
        for k in self._wheels:
            self._call(pybullet.changeDynamics, self.body, k,
                       lateralFriction=friction)

    def state(self):
        """Return the tracked point's posture, body velocities, tilt, wheels.

        Returns
        -------
        ndarray
            ``(x, y, yaw, u, r, tilt, w_R, w_L)``: the tracked point's
            position, the base's yaw wrapped to (-pi, pi]; u, r its
            forward and yaw velocities in the body frame; tilt the angle
            of the base's z axis from the vertical (rad); the wheel
            speeds the mean of each side, positive rolling forward.
        """
        position, orientation, linear, angular = self._origin()
        if self.robot.tracked_point == "com":
            position, linear = self._com()
        rotation = _matrix(orientation)
        u = float(rotation[:, 0] @ linear)      # R^T v, x component
        r = float(rotation[:, 2] @ angular)     # R^T omega, z component
        yaw = pybullet.getEulerFromQuaternion(orientation)[2]
        tilt = math.acos(min(1.0, max(-1.0, rotation[2, 2])))
        g = self.geometry
        joints = self._call(pybullet.getJointStates, self.body, self._wheels)
        speeds = [s * j[1] for s, j in zip(g.signs, joints)]
        n = len(g.left)
        return np.array([position[0], position[1], yaw, u, r, tilt,
                         sum(speeds[n:]) / len(g.right),
                         sum(speeds[:n]) / n])
