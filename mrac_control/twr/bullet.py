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

Needs the optional extra ``bullet`` (``pip install
"mrac_control[bullet]"``); `mrac_control.twr` does not import this
module.
"""

import numpy as np

from .._validation import as_sample_time, as_vector
from ..sim._watch import stop_error
from ..sim.results import SimulationResponse
from .models.bullet_world import (HuskyGeometry, HuskyOptions, HuskyWorld,
                           husky_geometry, as_husky_options)
from .control.registry import CONTROLLERS
from .feasibility import check_feasibility
from .models.limits import CommandLimits
from .loop import CONTROL_OUTPUTS, TRACKING_OUTPUTS
from .models.noise import as_seed
from .models.posture import body_frame_error, wrapped
from .stepping import TrackingController
from .trajectories import Trajectory
from .trajectory_scenario import trajectory_scenario
from .models.wheels import wheel_pair

__all__ = ["simulate_bullet", "husky_geometry", "HuskyOptions",
           "HuskyGeometry", "HeldCommand", "BULLET_OUTPUTS", "DEMAND_BOUND"]

#: Outputs after `TRACKING_OUTPUTS` and `CONTROL_OUTPUTS`: true posture
#: (heading continuous), measured body velocities, the applied (clipped)
#: commands, the wheel-speed commands and the measured wheel speeds, the
#: body's tilt from upright (rad), whether it flipped (0 or 1, kept),
#: and the outer controller's demand before any clipping or inner loop,
#: :math:`(u_b - u_1, r_b - u_2)` (the command itself for a controller
#: that does not report its signals). A controller with the adaptive
#: inner loop adds its learned efficiencies ``Lambda_u, Lambda_r``.
BULLET_OUTPUTS = ["x_a_true", "y_a_true", "psi_a_true", "u_a_true",
                  "r_a_true", "u_a_applied", "r_a_applied", "w_R", "w_L",
                  "w_R_true", "w_L_true", "tilt", "flipped", "u_demand",
                  "r_demand"]


#: A run stops as diverged when the controller's demand (before any
#: clipping) exceeds this many times the robot's limits: a law whose
#: gains run away is reported at once, not after the horizon.
DEMAND_BOUND = 1e3


class HeldCommand:
    """An open-loop controller: the same command at every sample.

    For open-loop runs of `simulate_bullet` (what the robot does with a
    given command), in place of a `TrackingController`.

    Parameters
    ----------
    u, r : float
        Forward speed (m/s) and turn rate (rad/s) to command, finite.
    sample_time : float, optional
        Sample time (s), > 0. Default 0.02.
    """

    def __init__(self, u, r, sample_time=0.02):
        self.command = (float(as_vector(u, "u", 1)[0]),
                        float(as_vector(r, "r", 1)[0]))
        self.sample_time = as_sample_time(sample_time, "sample_time",
                                          allow_continuous=False)

    def step(self, t, measured_posture, reference):
        """Return the held command, whatever the posture.

        Parameters
        ----------
        t : float
            Time of the sample (s), unused.
        measured_posture : sequence of 3 floats
            Unused.
        reference : sequence of 5 floats
            Unused.

        Returns
        -------
        (float, float)
            The command (u, r).
        """
        return self.command


def _controller(controller, scenario, Ts, discretization, design):
    """A stepping controller: built from a name, or the user's own."""
    if isinstance(controller, str):
        if controller not in CONTROLLERS:
            raise ValueError(f"controller: unknown name {controller!r}; "
                             f"choose one of {sorted(CONTROLLERS)}")
        return TrackingController(scenario, 0.02 if Ts is None else Ts,
                                  controller=controller,
                                  discretization=discretization)
    for label, value in (("discretization", discretization),
                         ("inner_loop", scenario.inner_loop),
                         ("design_limits", design)):
        if value is not None:
            raise ValueError(f"{label}: only for a controller given by "
                             f"name; a TrackingController has its own")
    if not callable(getattr(controller, "step", None)):
        raise TypeError(f"controller: expected a controller name or an "
                        f"object with step(t, measured_posture, reference)"
                        f" such as TrackingController, got "
                        f"{type(controller).__name__}")
    own = getattr(controller, "sample_time", None)
    if Ts is not None and own is not None and own != Ts:
        raise ValueError(f"controller: sampled at sample_time = {own}, not "
                         f"the given sample_time = {Ts}")
    if Ts is None and own is None:
        raise ValueError("sample_time: needed for a controller without a "
                         "sample_time")
    return controller


def _reference(trajectory, times, unwrap):
    """Rows x_b, y_b, psi_b, u_b, r_b at the sample times."""
    x_b, y_b = trajectory.position(times)
    psi_b = trajectory.heading(times)
    if unwrap:
        psi_b = np.unwrap(psi_b)
    return np.vstack([x_b, y_b, psi_b, trajectory.speed(times),
                      trajectory.yaw_rate(times)])


def _design_limits(value, robot_limits):
    """The limits a named controller is built for (or None)."""
    if isinstance(value, CommandLimits):
        return value
    if value is None or isinstance(value, bool):
        return robot_limits if value in (None, True) else None
    raise TypeError(f"design_limits: expected a bool or CommandLimits, got "
                    f"{type(value).__name__}")


def _check_feasible(trajectory, times, limits):
    """Refuse a reference the robot cannot follow within its limits."""
    report = check_feasibility(trajectory, max_speed=limits.speed,
                               max_yaw_rate=limits.turn_rate,
                               horizon=times[-1],
                               output_spacing=times[1] - times[0])
    if not report:
        worst = report.violations[0]
        what = worst.constraint.replace("_", " ")
        raise ValueError(f"trajectory: its {what} reaches {worst.peak:.4g} "
                         f"(at t = {worst.t_peak:.4g} s), beyond the "
                         f"robot's limit {worst.limit:.4g}: no controller "
                         f"can follow it; "
                         f"slow the trajectory down ({report})")


def _unwrap_step(previous, angle):
    """The angle plus the multiple of 2 pi nearest to `previous`."""
    return previous + float(wrapped(angle - previous))


def simulate_bullet(controller, trajectory, horizon=None, *, sample_time=None,
                    robot=None,
                    offset=(0.0, 0.0, 0.0), seed=0, discretization=None,
                    inner_loop=None, design_limits=None):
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
    >>> bool(run.flipped)
    False
    """
    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory: expected a Trajectory, got "
                        f"{type(trajectory).__name__}")
    Ts = None if sample_time is None else as_sample_time(
        sample_time, "sample_time", allow_continuous=False)
    robot = as_husky_options(robot)
    delta = as_vector(offset, "offset", 3)
    limits = CommandLimits(robot.max_speed, robot.max_turn_rate)
    design = _design_limits(design_limits, limits)
    scenario = trajectory_scenario(trajectory, offset=delta,
                                   horizon=horizon).replace(
        limits=design if isinstance(controller, str) else None,
        inner_loop=inner_loop)
    controller = _controller(controller, scenario, Ts, discretization,
                             design_limits)
    Ts = float(controller.sample_time) if Ts is None else Ts
    if scenario.horizon < Ts:
        raise ValueError(f"horizon: shorter than one sample (sample_time = "
                         f"{Ts:g} s), got {scenario.horizon:g}")
    count = int(np.floor(scenario.horizon / Ts * (1 + 1e-12)))
    substeps = int(np.ceil(Ts / robot.time_step * (1 - 1e-12)))
    times = Ts * np.arange(count + 1)
    _check_feasible(trajectory, times, limits)
    rng = np.random.default_rng(as_seed(seed, "seed"))
    with HuskyWorld(robot, scenario.posture_a, Ts / substeps) as world:
        run = _Run(controller, robot, world.geometry, scenario, rng)
        run.go(world, times, _reference(trajectory, times,
                                        robot.unwrap_heading), substeps)
    return run.response(trajectory)


class _Run:
    """The sample loop of `simulate_bullet` and what it records."""

    def __init__(self, controller, robot, geometry, scenario, rng):
        self.controller, self.robot, self.geometry = controller, robot, \
            geometry
        self.scenario, self.rng = scenario, rng
        describe = getattr(controller, "description", None)
        self.blocks = ([(b["name"], b["states"]) for b in describe()["blocks"]]
                       if callable(describe) else [])
        self.rows, self.states, self.flip_time = [], [], None
        self.divergence = None
        self.velocity = bool(getattr(controller, "inner_loop", False))

    def measure(self, state, heading):
        """The posture the controller reads: noisy, (un)wrapped."""
        noise = self.rng.normal(size=3) * [self.robot.position_noise,
                                           self.robot.position_noise,
                                           self.robot.heading_noise]
        psi = float(wrapped(state[2] + noise[2]))
        if self.robot.unwrap_heading:
            psi = _unwrap_step(heading, psi)
        return np.array([state[0] + noise[0], state[1] + noise[1], psi])

    def go(self, world, times, reference, substeps):
        """Step the controller and the physics over the samples."""
        R, b = self.geometry.wheel_radius, self.geometry.track_width
        limits = np.array([self.robot.max_speed, self.robot.max_turn_rate])
        true_psi = measured_psi = float(self.scenario.posture_a[2])
        command = np.zeros(2)
        for k, t in enumerate(times):
            state = world.state()
            true_psi = _unwrap_step(true_psi, state[2])
            measured = self.measure(state, measured_psi)
            measured_psi = measured[2]
            if self.flip_time is None and state[5] > self.robot.flip_angle:
                self.flip_time = float(t)
            if k < len(times) - 1:
                extra = ({"measured_velocity": state[3:5]} if self.velocity
                         else {})
                command = np.array(self.controller.step(
                    float(t), measured, reference[:, k], **extra),
                    dtype=float)
                if not np.all(np.isfinite(command)):
                    self.divergence = _stop(t, command, ("u_a", "r_a"))
                    break
            applied = np.clip(command, -limits, limits)
            wheels = wheel_pair(applied[0], applied[1], R, b)
            demand, learned = self._signals(reference[3:5, k], command)
            if not np.all(np.abs(demand) <= DEMAND_BOUND * limits):
                # recorded, then the run stops
                self.divergence = _stop(t, demand, ("u_demand", "r_demand"),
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

    def response(self, trajectory):
        """The recorded samples as a SimulationResponse."""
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
            output_labels=(TRACKING_OUTPUTS + CONTROL_OUTPUTS + BULLET_OUTPUTS
                           + (["Lambda_u", "Lambda_r"] if learned else [])),
            state_labels=labels, input_labels=["u_b", "r_b"], issiso=False,
            sysname="bullet_husky", engine="bullet",
            divergence=self.divergence, scenario=self.scenario,
            extra={"flipped": self.flip_time is not None,
                   "flip_time": self.flip_time,
                   "controller": self.controller, "geometry": self.geometry,
                   "robot": self.robot, "trajectory": trajectory})


def _stop(t, values, labels, bounds=None):
    """The `DivergenceError` of the first of `values` beyond its bound."""
    k = int(np.flatnonzero(~np.isfinite(values) if bounds is None
                           else ~(np.abs(values) <= bounds))[0])
    bound = (float(bounds[k]) if bounds is not None
             and np.isfinite(values[k]) else None)
    return stop_error("nonfinite" if bound is None else "bound",
                      time=float(t), signal=labels[k], value=float(values[k]),
                      bound=bound, prefix="Bullet run")
