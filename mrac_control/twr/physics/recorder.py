"""The sample loop of a physics run and what it records.

`Recorder` steps a controller and a world (any engine's, through the
world protocol: ``drive``, ``step``, ``state``, ``set_friction``) over
the sample times and turns the recorded samples into a
`SimulationResponse`.
"""

import numpy as np

from ...sim._watch import stop_error
from ...sim.results import SimulationResponse
from ..loop import CONTROL_OUTPUTS, TRACKING_OUTPUTS
from ..models.posture import body_frame_error, wrapped
from ..models.wheels import wheel_pair

__all__ = ["Recorder", "PHYSICS_OUTPUTS", "DEMAND_BOUND"]

#: Outputs after `TRACKING_OUTPUTS` and `CONTROL_OUTPUTS`: true posture
#: (heading continuous), measured body velocities, the applied (clipped)
#: commands, the wheel-speed commands and the measured wheel speeds, the
#: body's tilt from upright (rad), whether it flipped (0 or 1, kept),
#: and the outer controller's demand before any clipping or inner loop,
#: :math:`(u_b - u_1, r_b - u_2)` (the command itself for a controller
#: that does not report its signals). A controller with the adaptive
#: inner loop adds its learned efficiencies ``Lambda_u, Lambda_r``.
PHYSICS_OUTPUTS = ["x_a_true", "y_a_true", "psi_a_true", "u_a_true",
                   "r_a_true", "u_a_applied", "r_a_applied", "w_R", "w_L",
                   "w_R_true", "w_L_true", "tilt", "flipped", "u_demand",
                   "r_demand"]

#: A run stops as diverged when the controller's demand (before any
#: clipping) exceeds this many times the robot's limits: a law whose
#: gains run away is reported at once, not after the horizon.
DEMAND_BOUND = 1e3

#: How a run's divergence names its engine.
_LABELS = {"bullet": "Bullet", "mujoco": "MuJoCo"}


def _unwrap_step(previous, angle):
    """The angle plus the multiple of 2 pi nearest to `previous`."""
    return previous + float(wrapped(angle - previous))


class Recorder:
    """The sample loop of `simulate_physics` and what it records.

    Parameters
    ----------
    controller : object
        With ``step(t, measured_posture, reference)``.
    options : PhysicsOptions
        Noise, friction change, flip angle, heading unwrapping.
    geometry : DriveGeometry
        The robot's R, b and limits.
    scenario : Scenario
        The run's scenario (its start posture).
    rng : numpy.random.Generator
        The measurement noise's.
    engine : str, optional
        The engine's name, for the divergence's message.
    """

    def __init__(self, controller, options, geometry, scenario, rng,
                 engine="bullet"):
        self.controller, self.options, self.geometry = controller, options, \
            geometry
        self.scenario, self.rng = scenario, rng
        self.engine_label = _LABELS.get(engine, engine)
        describe = getattr(controller, "description", None)
        self.blocks = ([(b["name"], b["states"]) for b in describe()["blocks"]]
                       if callable(describe) else [])
        self.rows, self.states, self.flip_time = [], [], None
        self.divergence = None
        self.velocity = bool(getattr(controller, "inner_loop", False))

    def measure(self, state, heading):
        """The posture the controller reads: noisy, (un)wrapped."""
        o = self.options
        noise = self.rng.normal(size=3) * [o.position_noise,
                                           o.position_noise, o.heading_noise]
        psi = float(wrapped(state[2] + noise[2]))
        if o.unwrap_heading:
            psi = _unwrap_step(heading, psi)
        return np.array([state[0] + noise[0], state[1] + noise[1], psi])

    def _velocity(self, state):
        """The measured body velocities an inner loop reads."""
        if self.options.velocity_noise == 0.0:
            return state[3:5]
        return state[3:5] + self.options.velocity_noise * self.rng.normal(
            size=2)

    def go(self, world, times, reference, substeps):
        """Step the controller and the physics over the samples."""
        R, b = self.geometry.wheel_radius, self.geometry.track_width
        limits = np.array([self.geometry.max_speed,
                           self.geometry.max_turn_rate])
        change = self.options.friction_change
        true_psi = measured_psi = float(self.scenario.posture_a[2])
        command = np.zeros(2)
        for k, t in enumerate(times):
            state = world.state()
            true_psi = _unwrap_step(true_psi, state[2])
            measured = self.measure(state, measured_psi)
            measured_psi = measured[2]
            if (self.flip_time is None
                    and state[5] > self.options.flip_angle):
                self.flip_time = float(t)
            if k < len(times) - 1:
                extra = ({"measured_velocity": self._velocity(state)}
                         if self.velocity else {})
                command = np.array(self.controller.step(
                    float(t), measured, reference[:, k], **extra),
                    dtype=float)
                if not np.all(np.isfinite(command)):
                    self.divergence = self._stop(t, command, ("u_a", "r_a"))
                    break
            applied = np.clip(command, -limits, limits)
            wheels = wheel_pair(applied[0], applied[1], R, b)
            demand, learned = self._signals(reference[3:5, k], command)
            if not np.all(np.abs(demand) <= DEMAND_BOUND * limits):
                # recorded, then the run stops
                self.divergence = self._stop(t, demand,
                                             ("u_demand", "r_demand"),
                                             DEMAND_BOUND * limits)
            self.rows.append(np.concatenate([
                [t], measured, reference[:, k], [state[0], state[1], true_psi],
                state[3:5], command, applied, wheels, state[6:8],
                [state[5], float(self.flip_time is not None)], demand,
                learned]))
            self.states.append(self._controller_state())
            if self.divergence is not None:
                break
            if k < len(times) - 1:
                if change is not None and t >= change[0]:
                    world.set_friction(change[1])
                    change = None
                world.drive(*wheels)
                world.step(substeps)

    def _signals(self, velocity_b, command):
        """The outer demand and any learned efficiencies of this sample."""
        signals = getattr(self.controller, "last_signals", None) or {}
        if "u[0]" in signals:
            demand = velocity_b - [signals["u[0]"], signals["u[1]"]]
        else:
            demand = command
        self.learned = "Lambda_u" in signals
        return demand, ([signals["Lambda_u"], signals["Lambda_r"]]
                        if self.learned else [])

    def _controller_state(self):
        if not self.blocks:
            return np.zeros(0)
        state = self.controller.state
        return np.concatenate([state[name] for name, _ in self.blocks])

    def _stop(self, t, values, labels, bounds=None):
        """The `DivergenceError` of the first of `values` beyond its bound."""
        k = int(np.flatnonzero(~np.isfinite(values) if bounds is None
                               else ~(np.abs(values) <= bounds))[0])
        bound = (float(bounds[k]) if bounds is not None
                 and np.isfinite(values[k]) else None)
        return stop_error("nonfinite" if bound is None else "bound",
                          time=float(t), signal=labels[k],
                          value=float(values[k]), bound=bound,
                          prefix=f"{self.engine_label} run")

    def response(self, sysname, engine, extra):
        """The recorded samples as a SimulationResponse.

        Parameters
        ----------
        sysname : str
            The response's system name.
        engine : str
            The engine's name.
        extra : dict
            Entries of its ``info`` beyond the flags.

        Returns
        -------
        SimulationResponse
        """
        rows = np.array(self.rows).T
        (t, x_a, y_a, psi_a, x_b, y_b, psi_b, u_b, r_b, x_t, y_t, psi_t,
         u_m, r_m, u_a, r_a, u_c, r_c, w_R, w_L, w_Rm, w_Lm, tilt,
         flipped, u_d, r_d) = rows[:26]
        learned = list(rows[26:])
        error = body_frame_error([x_t, y_t, psi_t], [x_b, y_b,
                                                     np.unwrap(psi_b)])
        outputs = np.vstack([x_a, y_a, psi_a, x_b, y_b, psi_b, *error,
                             u_a, r_a, u_b - u_d, r_b - r_d,
                             x_t, y_t, psi_t, u_m, r_m, u_c, r_c, w_R, w_L,
                             w_Rm, w_Lm, tilt, flipped, u_d, r_d, *learned])
        labels = [f"{name}_{s}" for name, states in self.blocks
                  for s in states]
        return SimulationResponse(
            t, outputs, np.array(self.states).reshape(len(t), len(labels)).T,
            np.vstack([u_b, r_b]),
            output_labels=(TRACKING_OUTPUTS + CONTROL_OUTPUTS + PHYSICS_OUTPUTS
                           + (["Lambda_u", "Lambda_r"] if learned else [])),
            state_labels=labels, input_labels=["u_b", "r_b"], issiso=False,
            sysname=sysname, engine=engine,
            divergence=self.divergence, scenario=self.scenario,
            extra={"flipped": self.flip_time is not None,
                   "flip_time": self.flip_time, **extra})
