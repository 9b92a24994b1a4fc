"""One headless MuJoCo world holding a differential-drive robot.

`MujocoWorld` is the MuJoCo side of the physics layer's world protocol
(`mrac_control.twr.physics.bullet_world.BulletWorld` is the Bullet
side): one `mujoco.MjModel` and `mujoco.MjData` per object, a ground
plane, the robot of a `Robot` description loaded from its URDF or MJCF
file (see `mrac_control.twr.physics.mujoco_model` for the rules that
make a URDF's masses and frictions Bullet's), a velocity servo with a
torque limit on every driven wheel, and the tracked point's posture and
body velocities. No renderer; MuJoCo is deterministic, so equal
arguments give equal numbers, bit for bit. Importing this module needs
`mujoco`.
"""

import math

import numpy as np

from .mujoco_model import base_bodies, joint_infos, load_spec, mujoco
from .detect import find_drive
from .robot import Robot, model_path

__all__ = ["MujocoWorld", "SETTLE_TIME"]

#: Time the robot stands still on the ground before t = 0 (s).
SETTLE_TIME = 0.25
_GRAVITY = (0.0, 0.0, -9.81)


def _yaw_quaternion(yaw):
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def _lowest_point(model, data, bodies):
    """Lowest z of the collision shapes of the given bodies."""
    lowest = math.inf
    for g in range(model.ngeom):
        if model.geom_bodyid[g] not in bodies or not (
                model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        rotation = data.geom_xmat[g].reshape(3, 3)
        centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        z = data.geom_xpos[g, 2] + rotation[2] @ centre
        lowest = min(lowest, z - np.abs(rotation[2]) @ half)
    return 0.0 if lowest == math.inf else float(lowest)


class MujocoWorld:
    """A headless MuJoCo world with a ground plane and a robot.

    A context manager: entering builds the model (the robot standing on
    the ground at `posture`, its lowest collision point at z = 0) and
    lets it settle for `SETTLE_TIME` with the wheels held; leaving frees
    it. The solver settings are the class attributes below, chosen by
    the convergence check of ``benchmarks/mujoco_step.py``: from 0.25 ms
    to 0.125 ms the two-wheel robot's open-loop and tracking results
    change by less than 20 % or 0.1 cm; a skid steer's do not converge
    (the Husky's turn grows by about 15 % per halving: MuJoCo's soft
    contacts lift a sliding wheel, measured as hops, by an amount that
    shrinks with the step), and 0.125 ms would cost over 2 s of CPU per
    40 s run. A 40 s run at 50 Hz costs about 1.2-1.5 s.

    Parameters
    ----------
    robot : Robot
        The description: model file, wheels, limits, friction, payload,
        tracked point.
    posture : sequence of 3 floats, optional
        Initial (x, y, yaw) of the robot's root frame (m, m, rad).
        Default the origin.
    time_step : float, optional
        Physics step (s), > 0; default `DEFAULT_TIME_STEP`.
    ground : bool, optional
        Add the ground plane (default True).

    Notes
    -----
    Each driven wheel has a velocity servo, torque
    :math:`k_v (\\omega^* - \\omega)` clamped to
    ``geometry.motor_torque``, with :math:`k_v` the torque limit over
    `SERVO_SPEED_ERROR` times the wheels' top speed (the servo saturates
    beyond a 1 % speed error). MuJoCo combines two shapes' frictions by
    their maximum where Bullet multiplies them, so the ground's friction
    is zero here and every contact takes the robot shape's own: the
    wheels' is ``robot.friction`` (default 1.0), the same wheel-ground
    coefficient as Bullet's on its ground of 1.0; a caster keeps its
    model's. The payload sits at the centre of mass of the base's
    heaviest link, whose inertia scales with its mass.
    """

    #: The physics step (s) a world uses unless told otherwise.
    DEFAULT_TIME_STEP = 0.00025
    #: MuJoCo's integrator, friction cone and the ground's contact
    #: dimension (3: sliding friction only, as Bullet's default).
    INTEGRATOR = "implicitfast"
    CONE = "pyramidal"
    CONDIM = 3
    #: Speed error (a fraction of the wheels' top speed) at which a wheel
    #: servo reaches its torque limit.
    SERVO_SPEED_ERROR = 0.01

    def __init__(self, robot, posture=(0.0, 0.0, 0.0), time_step=None,
                 ground=True):
        if not isinstance(robot, Robot):
            raise TypeError(f"robot: expected a Robot, got "
                            f"{type(robot).__name__}")
        self.robot = robot
        self.posture = tuple(float(v) for v in posture)
        if time_step is None:
            time_step = self.DEFAULT_TIME_STEP
        if not (isinstance(time_step, (int, float)) and time_step > 0):
            raise ValueError(f"time_step: expected a positive number, got "
                             f"{time_step!r}")
        self.time_step = float(time_step)
        self.ground = bool(ground)
        self.model = self.data = None

    def __enter__(self):
        try:
            self._build()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        """Free the model and data (once)."""
        self.model = self.data = None

    def _build(self):
        path = model_path(self.robot)
        spec, limits = load_spec(path)
        top = spec.worldbody.first_body()
        top.name = top.name or "robot"
        root_name = top.name
        model = spec.compile()
        data = mujoco.MjData(model)
        root = model.body(root_name).id
        adr = model.jnt_qposadr[model.body_jntadr[root]]
        data.qpos[adr:adr + 3] = 0.0      # at the origin, as the file turns it
        mujoco.mj_kinematics(model, data)
        geometry = find_drive(joint_infos(model, data, root, limits),
                              self.robot)
        lift = -_lowest_point(model, data, set(range(1, model.nbody)))
        self._add_payload(spec, model, root)
        self._add_drive(spec, model, geometry)
        self._set_options(spec)
        if path.lower().endswith(".urdf"):
            spec.compiler.fusestatic = True     # MuJoCo's URDF default
        self.model = model = spec.compile()
        self.data = data = mujoco.MjData(model)
        self._root = root = model.body(root_name).id
        self._qadr = model.jnt_qposadr[model.body_jntadr[root]]
        self._vadr = model.jnt_dofadr[model.body_jntadr[root]]
        self._wheels(geometry)
        base = base_bodies(model, root)
        self.geometry = geometry._replace(
            total_mass=float(model.body_subtreemass[root]),
            base_mass=float(sum(model.body_mass[b] for b in base)))
        x, y, yaw = self.posture
        q0 = model.qpos0[self._qadr:self._qadr + 7]
        quat = np.empty(4)
        mujoco.mju_mulQuat(quat, _yaw_quaternion(yaw), q0[3:])
        data.qpos[self._qadr:self._qadr + 7] = [x, y, lift, *quat]
        self.drive(0.0, 0.0)
        self.step(int(round(SETTLE_TIME / self.time_step)))

    def _add_payload(self, spec, model, root):
        if not self.robot.payload:
            return
        heaviest = max(base_bodies(model, root),
                       key=lambda b: model.body_mass[b])
        mass = float(model.body_mass[heaviest])
        body = spec.body(model.body(heaviest).name)
        scale = (mass + self.robot.payload) / mass if mass > 0 else 1.0
        body.explicitinertial = True
        body.mass = mass + self.robot.payload
        body.ipos = model.body_ipos[heaviest]
        body.iquat = model.body_iquat[heaviest]
        body.inertia = model.body_inertia[heaviest] * scale
        body.fullinertia = [np.nan] * 6

    def _add_drive(self, spec, model, geometry):
        """Wheel friction and one velocity servo per driven wheel."""
        wheels = set(geometry.wheels)
        for actuator in list(spec.actuators):
            if actuator.target in wheels:
                spec.delete(actuator)
        friction = 1.0 if self.robot.friction is None else self.robot.friction
        top_speed = geometry.max_speed / geometry.wheel_radius
        kv = geometry.motor_torque / (self.SERVO_SPEED_ERROR * top_speed)
        for name in geometry.wheels:
            body = spec.body(model.body(model.joint(name).bodyid[0]).name)
            for geom in body.geoms:
                geom.friction = [friction, 0.0, 0.0]
            actuator = spec.add_actuator(
                name=f"servo_{name}", target=name,
                trntype=mujoco.mjtTrn.mjTRN_JOINT)
            actuator.gaintype = mujoco.mjtGain.mjGAIN_FIXED
            actuator.gainprm[0] = kv
            actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
            actuator.biasprm[:3] = [0.0, 0.0, -kv]
            actuator.ctrllimited = False
            actuator.forcelimited = True
            actuator.forcerange = [-geometry.motor_torque,
                                   geometry.motor_torque]

    def _set_options(self, spec):
        spec.option.timestep = self.time_step
        spec.option.gravity = _GRAVITY
        spec.option.integrator = getattr(
            mujoco.mjtIntegrator, f"mjINT_{self.INTEGRATOR.upper()}")
        spec.option.cone = getattr(mujoco.mjtCone,
                                   f"mjCONE_{self.CONE.upper()}")
        if self.ground:
            spec.worldbody.add_geom(
                name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE,
                size=[0.0, 0.0, 1.0], friction=[0.0, 0.0, 0.0],
                condim=self.CONDIM)

    def _wheels(self, geometry):
        model = self.model
        self._actuators = [model.actuator(f"servo_{n}").id
                           for n in geometry.wheels]
        self._dofs = [model.jnt_dofadr[model.joint(n).id]
                      for n in geometry.wheels]
        self._signs = np.array(geometry.signs)
        self._n_left = len(geometry.left)
        bodies = {model.joint(n).bodyid[0] for n in geometry.wheels}
        self._wheel_geoms = [g for g in range(model.ngeom)
                             if model.geom_bodyid[g] in bodies]

    def drive(self, w_R, w_L):
        """Command the wheel speeds (rad/s, positive rolls forward).

        Parameters
        ----------
        w_R, w_L : float
            Targets of every wheel on the right and on the left; each
            servo's torque stays within ``geometry.motor_torque``.
        """
        n = self._n_left
        speeds = np.empty(len(self._actuators))
        speeds[:n], speeds[n:] = w_L, w_R
        self.data.ctrl[self._actuators] = self._signs * speeds

    def step(self, count=1):
        """Advance the physics by `count` time steps.

        Parameters
        ----------
        count : int, optional
            Number of steps (default 1).
        """
        if count > 0:
            mujoco.mj_step(self.model, self.data, nstep=int(count))

    def set_friction(self, friction):
        """Change the wheel-ground friction coefficient from now on.

        Parameters
        ----------
        friction : float
            Coulomb coefficient, > 0.
        """
        if not (isinstance(friction, (int, float)) and friction > 0):
            raise ValueError(f"friction: expected a positive number, got "
                             f"{friction!r}")
        self.model.geom_friction[self._wheel_geoms, 0] = float(friction)

    def state(self):
        """Return the tracked point's posture and velocities, tilt, wheels.

        Returns
        -------
        ndarray
            ``(x, y, yaw, u, r, tilt, w_R, w_L)``: the tracked point's
            position (the root frame's origin, or the robot's centre of
            mass), the root's yaw wrapped to (-pi, pi]; u, r the tracked
            point's forward velocity and the yaw rate in the body frame;
            tilt the angle of the body's z axis from the vertical (rad);
            the mean wheel speed of each side (positive rolls forward).
        """
        model, data = self.model, self.data
        q = data.qpos[self._qadr:self._qadr + 7]
        v = data.qvel[self._vadr:self._vadr + 6]
        rotation = np.empty(9)
        mujoco.mju_quat2Mat(rotation, q[3:])
        rotation = rotation.reshape(3, 3)
        position, velocity = q[:3], v[:3]
        if self.robot.tracked_point == "com":
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            mujoco.mj_comVel(model, data)
            mujoco.mj_subtreeVel(model, data)
            position = data.subtree_com[self._root]
            velocity = data.subtree_linvel[self._root]
        yaw = math.atan2(rotation[1, 0], rotation[0, 0])
        if yaw == -math.pi:
            yaw = math.pi
        tilt = math.acos(min(1.0, max(-1.0, rotation[2, 2])))
        wheels = self._signs * data.qvel[self._dofs]
        n = self._n_left
        return np.array([position[0], position[1], yaw,
                         float(rotation[:, 0] @ velocity), float(v[5]), tilt,
                         wheels[n:].mean(), wheels[:n].mean()])
