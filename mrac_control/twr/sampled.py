"""The tracking loop with a sampled (digital) controller.

The continuous part -- robots A and B and the true posture error -- is
one plant; the digital part -- the posture error computed from the
measured posture, the sampled law (and reference model) and the command
block -- is one discrete-time controller. `mrac_control.sampled_system`
joins them through a zero-order hold and `mrac_control.simulate` runs
them.
"""

from dataclasses import replace
from typing import NamedTuple

import control as ct
import numpy as np

from .._validation import as_budget, as_positive_scalar, as_sample_time
from ..blocks.discrete import DISCRETIZATIONS, discretize
from ..blocks.gains import initial_state
from ..sim._sampling import fine_grid
from ..sim.engines import DEFAULT_ATOL, DEFAULT_RTOL
from ..sim.response import as_guards, simulate
from ..sim.sampled import sampled_system
from .control.command import velocity_command
from .control.adaptation_gate import sampled_gate
from .control.registry import controller_blocks
from .guards import DEFAULT_VELOCITY_BOUND
from .models.kinematics import unicycle
from .control.inner_loop import DEMAND_SIGNALS, LEARNED_EFFICIENCY, MEASURED_VELOCITY
from .loop import CONTROL_OUTPUTS, TRACKING_OUTPUTS, diagnostic_outputs
from .models.posture import posture_error
from .models.robot_a import robot_a_block
from .feasibility import check_reference_limits
from .run_cost import check_run_cost

__all__ = ["SampledLoop", "sampled_loop", "digital_controller",
           "simulate_sampled", "check_sample_time",
           "MEASURED_POSTURE", "REFERENCE_POSTURE"]

#: Robot A's posture as the controller reads it (delayed, quantised).
MEASURED_POSTURE = ["x_a", "y_a", "psi_a"]
#: Robot B's posture: the reference, known to the controller at once.
REFERENCE_POSTURE = ["x_b", "y_b", "psi_b"]


class SampledLoop(NamedTuple):
    """Plant and digital controller of a sampled tracking loop.

    A named tuple, built by `sampled_loop`; the parameters are its
    fields.

    Parameters
    ----------
    plant : control.InterconnectedSystem
        Robots B and A and the posture error (continuous): inputs
        ``u_b, r_b, u_a, r_a``, outputs `TRACKING_OUTPUTS` (and
        `ROBOT_OUTPUTS` for a realistic robot, `DYNAMIC_OUTPUTS` for a
        dynamic one).
    controller : control.InterconnectedSystem
        Discrete-time (``dt = sample_time``): inputs the postures,
        ``u_b, r_b``, ``r[k]`` (and the measured velocities ``u_a_true, r_a_true``
        for an inner velocity loop); outputs ``u_a, r_a, u[0], u[1]``
        (then an inner loop's, see `digital_controller`).
    X0, Z0 : ndarray
        Initial states of plant and controller.
    blocks : tuple
        The controller's sampled blocks: posture error, command, law
        and helpers (reference model), in that order.
    """

    plant: object
    controller: object
    X0: np.ndarray
    Z0: np.ndarray
    blocks: tuple


def sampled_loop(scenario, sample_time, controller="mrac",
                 discretization=None, *, wrap=True):
    """Build the plant and the digital controller of a scenario.

    Parameters
    ----------
    scenario : Scenario
        The set-up.
    sample_time : float
        Sample time > 0 (s).
    controller : str or control.InputOutputSystem, optional
        As in `mrac_control.twr.controller_blocks`; continuous blocks are
        sampled with `mrac_control.blocks.discrete.discretize` (the law by
        `discretization`, the reference model exactly), a block already
        at ``dt = sample_time`` is kept.
    discretization : str, optional
        Rule of the sampled gain update, see
        `mrac_control.blocks.discrete.DISCRETIZATIONS`; default ``'euler'``.
    wrap : bool, optional
        Wrap the measured heading error to (-pi, pi] (default True),
        see `digital_controller`.

    Returns
    -------
    SampledLoop
        The continuous plant, the discrete controller and their initial
        states.
    """
    scenario = scenario.check()
    Ts = as_sample_time(sample_time, "sample_time", allow_continuous=False)
    if scenario.inner_loop is not None and scenario.robot is None:
        raise ValueError("inner_loop: the kinematic robot A has no measured "
                         "velocities to close on; give the scenario a robot "
                         "(RobotOptions or DynamicRobot)")
    digital, Z0, blocks = digital_controller(
        controller_blocks(controller, scenario), Ts, discretization,
        wrap=wrap)
    robot_a, extra = robot_a_block(scenario.robot)
    x0_a = (scenario.posture_a if scenario.robot is None
            else scenario.robot.initial_state(scenario.posture_a))
    plant = ct.interconnect(
        [unicycle("b"), robot_a, posture_error()],
        inputs=["u_b", "r_b", "u_a", "r_a"],
        outputs=TRACKING_OUTPUTS + list(extra), name="twr_plant")
    X0 = initial_state(plant, {"robot_a": x0_a,
                               "robot_b": scenario.posture_b})
    return SampledLoop(plant, digital, X0, Z0, blocks)


def digital_controller(law_blocks, sample_time, discretization=None, *,
                       wrap=True):
    """Sample the blocks of a controller and join them into one.

    The controller reads robot A's posture as a robot reports it: the
    heading may be wrapped to (-pi, pi] (as Bullet, an IMU, odometry
    and ROS give it) or carry any multiple of 2 pi, and so may the
    reference heading. The posture error it computes from them wraps
    psi_e to (-pi, pi] (`mrac_control.twr.posture_error` with
    ``wrap=True``) before any law reads it, so every controller, its
    integrators and its adaptive gains see the heading error of the
    continuous headings whenever those are less than half a turn apart,
    and never a 2 pi jump.

    Parameters
    ----------
    law_blocks : ControllerBlocks
        Continuous (or already sampled) law and helper blocks, and their
        initial states, from `mrac_control.twr.controller_blocks`.
    sample_time : float
        Sample time > 0 (s).
    discretization : str, optional
        Rule of the sampled law; default ``'euler'``.
    wrap : bool, optional
        Wrap the measured heading error psi_e to (-pi, pi]. Default
        True; False keeps the raw difference psi_b - psi_a, which is
        right only for continuous headings (it differs from the wrapped
        one only where the two are pi or more apart, e.g. psi_e = -pi
        exactly at the start of
        ``get_scenario('circle_reversed')``).

    Returns
    -------
    controller : control.InterconnectedSystem
        Inputs `MEASURED_POSTURE`, `REFERENCE_POSTURE`, ``u_b, r_b``,
        the ``r[k]`` read by a block and, with an inner velocity loop,
        `MEASURED_VELOCITY`; outputs ``u_a, r_a, u[0], u[1]``, then the
        inner loop's demand ``u_d, r_d`` (and learned ``Lambda_u,
        Lambda_r``).
    Z0 : ndarray
        Its initial state.
    blocks : tuple
        Posture error, the command blocks (command, inner loop), then
        the sampled law blocks.
    """
    Ts = sample_time
    _check_discretization(discretization, law_blocks)
    sampled = tuple(discretize(block, Ts, discretization)
                    for block in law_blocks.blocks)
    command = (tuple(discretize(sampled_gate(block, Ts), Ts, discretization)
                     for block in law_blocks.command)
               if law_blocks.command is not None
               else (velocity_command(dt=Ts),))
    blocks = (posture_error(wrap, name="measured_error", dt=Ts), *command,
              *sampled)
    reference = sorted({label for block in sampled
                        for label in block.input_labels
                        if label.startswith("r[")},
                       key=lambda s: int(s[2:-1]))
    read = {label for block in blocks for label in block.input_labels}
    velocity = [s for s in MEASURED_VELOCITY if s in read]
    produced = [s for block in command for s in block.output_labels]
    extra = [s for s in DEMAND_SIGNALS + LEARNED_EFFICIENCY if s in produced]
    digital = ct.interconnect(
        blocks, inputs=[*MEASURED_POSTURE, *REFERENCE_POSTURE, "u_b", "r_b",
                        *reference, *velocity],
        outputs=CONTROL_OUTPUTS + extra, name="controller", dt=Ts,
        ignore_outputs=diagnostic_outputs(blocks))
    return digital, initial_state(digital, law_blocks.initial_state), blocks


def _check_discretization(rule, law_blocks):
    """Refuse an unknown rule, whether or not a block has states to use it.

    A static law (Kanayama's, LQR, pole placement) is only evaluated at
    the samples, so no rule changes it; an unknown name is refused all
    the same, naming the rules the sampled controllers support.
    """
    if rule is None or (isinstance(rule, str) and rule in DISCRETIZATIONS):
        return
    blocks = tuple(law_blocks.blocks) + tuple(law_blocks.command or ())
    stateful = [b.name for b in blocks if b.nstates
                and not isinstance(b, ct.StateSpace)]
    what = (f"the law blocks {stateful} sample their states by it" if stateful
            else "this controller's law has no states to discretise (it is "
                 "evaluated at the samples), and every rule runs it the same")
    raise ValueError(f"discretization: unknown rule {rule!r}; the sampled "
                     f"controllers support {sorted(DISCRETIZATIONS)} ({what})")


def check_sample_time(sample_time, horizon, what="the horizon"):
    """Refuse a sample time longer than the horizon it samples."""
    if sample_time > horizon:
        raise ValueError(f"sample_time: {sample_time:g} s is longer than "
                         f"{what} ({horizon:g} s): the controller would "
                         f"run once, at t = 0, and hold its first command")


def _per_signal(value, name, signals):
    """A scalar or dict for the given signals, as a dict (or None)."""
    if value is None or isinstance(value, dict):
        return value
    value = as_positive_scalar(value, name, allow_zero=(name == "delay"))
    return {signal: value for signal in signals}


def simulate_sampled(scenario, horizon=None, *, sample_time, controller="mrac",
                     delay=0.0, quantization=None, discretization=None,
                     method="RK45", rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL,
                     guards=None, velocity_bound="auto", time_limit=None):
    """Simulate a scenario with a digital controller (sampled data).

    Robot A's posture is measured every `sample_time` seconds, `delay`
    samples late and quantised (an inner velocity loop's measured
    velocities ``u_a_true, r_a_true`` are read at the sample, without
    delay or quantisation, unless `delay` or `quantization` is a dict
    naming them); the controller's commands are held
    between samples; robot B's posture (the reference) is known to the
    controller at each sample without delay. The loop of `sampled_loop`
    runs in the sampled mode of `mrac_control.simulate`.

    Parameters
    ----------
    scenario : Scenario
        The set-up.
    horizon : float, optional
        Horizon (s); default ``scenario.horizon``.
    sample_time : float
        Sample time > 0 (s), at most `horizon`.
    controller : str or control.InputOutputSystem, optional
        See `sampled_loop`.
    delay : float or dict, optional
        Delay of robot A's measured posture in samples (whole or
        fractional), or ``{signal: samples}``. Default 0.
    quantization : float or dict, optional
        Quantisation step of robot A's measured posture and of the
        commands ``u_a, r_a`` (one number for all five, in their own
        units), or ``{signal: step}``. Default none. A step larger than
        its signal over the run (100 m on the paper's 4 m circle) gives
        a `RuntimeWarning`, see `mrac_control.sampled_system`.
    discretization : str, optional
        Rule of the sampled law; default ``'euler'``.
    method : str, optional
        Method of `scipy.integrate.solve_ivp`. Default ``'RK45'``.
    rtol, atol : float, optional
        Tolerances of the solver. Defaults 1e-6 and 1e-9.
    guards : mrac_control.Guards, optional
        What stops the run, checked at every sample (see
        `mrac_control.simulate`): the adaptive gains' ``gain_bound``,
        ``state_bound`` on every other state (``'auto'``: 1e8),
        ``bounds`` by state or command label, ``max_wall_time`` and
        ``on_divergence``; a sampled loop has no step budget. Default
        ``Guards()``.
    velocity_bound : 'auto', float or None, optional
        Bound on the commands ``u_a, r_a`` as held; ``'auto'``
        (default): `mrac_control.twr.guards.DEFAULT_VELOCITY_BOUND`, as
        `simulate` bounds them; None: none. ``guards.bounds`` naming
        ``u_a`` or ``r_a`` overrides it.
    time_limit : float, optional
        Limit (s) of the estimated computing time (horizon / sample_time
        samples at about 1 ms each, see
        `mrac_control.twr.run_cost.check_run_cost`); default None: 600 s.

    Returns
    -------
    SimulationResponse
        As `mrac_control.simulate` of a sampled loop, with the outputs of
        `simulate` (``x_e, y_e, psi_e`` are the true continuous errors,
        ``u_a, r_a, u[0], u[1]`` the held commands) on a grid of spacing
        ``min(scenario.output_spacing, sample_time)`` or finer, whole in
        each sample interval;
        its ``samples`` hold what the controller read and wrote, its
        ``scenario`` the scenario.

    Raises
    ------
    DivergenceError
        On divergence, when ``guards.on_divergence='raise'``.
    ValueError, TypeError
        For a bad scenario field or option, a sample time longer than
        the horizon, a reference beyond ``scenario.limits``, or a run
        estimated beyond `time_limit`; the message names the argument.

    Examples
    --------
    >>> from mrac_control import twr
    >>> resp = twr.simulate(twr.paper_scenario(), horizon=1.0,
    ...                     sample_time=0.05)
    >>> resp.samples.time[:3].tolist()
    [0.0, 0.05, 0.1]
    """
    scenario = scenario.check()
    T = (scenario.horizon if horizon is None
         else as_positive_scalar(horizon, "horizon"))
    guards = as_guards(guards)
    Ts = as_sample_time(sample_time, "sample_time", allow_continuous=False)
    check_sample_time(Ts, T)
    check_run_cost(scenario, T, method=method, sample_time=Ts,
                   time_limit=time_limit)
    check_reference_limits(scenario, T)
    loop = sampled_loop(scenario, sample_time, controller, discretization)
    nref = sum(1 for s in loop.controller.input_labels if s.startswith("r["))

    def exogenous(t):
        u_b, r_b = scenario.velocities(np.array([t]))
        return np.concatenate([u_b, r_b, scenario.r[:nref]])

    if not (callable(scenario.u_b) or callable(scenario.r_b)):
        exogenous = exogenous(0.0)  # constant: no call per solver step

    bound = as_budget(velocity_bound, "velocity_bound", DEFAULT_VELOCITY_BOUND)
    bounds = {} if bound is None else {"u_a": bound, "r_a": bound}
    bounds.update(guards.bounds or {})
    system = sampled_system(
        loop.plant, loop.controller, sample_time=Ts,
        delay=_per_signal(delay, "delay", MEASURED_POSTURE),
        quantization=_per_signal(quantization, "quantization",
                                 MEASURED_POSTURE + ["u_a", "r_a"]))
    response = simulate(
        system, fine_grid(T, Ts, min(scenario.output_spacing, Ts)), exogenous,
        {"plant": loop.X0, "controller": loop.Z0},
        guards=replace(guards, bounds=bounds or None), method=method,
        rtol=rtol, atol=atol)
    return response.replace(scenario=scenario)
