"""Simulation of the tracking loop of a scenario."""

from dataclasses import replace

import numpy as np

from .._validation import (as_positive_scalar, as_solver_method,
                           as_tolerance)
from ..blocks.gains import initial_state
from ..sim.loop import create_mrac_iosystem
from ..sim.engines import DEFAULT_ATOL, DEFAULT_RTOL, as_engine
from ..sim.response import ELSEWHERE, SIMULATE_ENGINES
from ..sim.response import simulate as run_loop
from ..blocks.refmodel import reference_model
from .control.registry import controller_blocks
from .feasibility import check_reference_limits
from .guards import (loop_command_bounds, restated_response,
                     velocity_bounds, wheel_limits)
from .loop import tracking_loop
from .models.posture import linearized_plant
from .control.inner_loop import inner_loop_outputs
from .models.robot import RobotOptions
from .models.robot_a import robot_a_block
from .run_cost import check_run_cost
from .scenario import MAX_OUTPUT_POINTS, Scenario
from ..sim.response import as_guards
from .sampled import simulate_sampled

__all__ = ["build_loop", "simulate", "simulate_linear", "time_points",
           "loop_blocks", "loop_initial_state", "loop_inputs",
           "MAX_OUTPUT_POINTS"]


def time_points(scenario, horizon=None):
    """Return the output time grid 0, spacing, ..., horizon of a scenario.

    Parameters
    ----------
    scenario : Scenario
        The set-up.
    horizon : float, optional
        Horizon (> 0, s); default ``scenario.horizon``.

    Returns
    -------
    ndarray
        Evenly spaced times from 0 to `horizon`, spaced as close to
        ``scenario.output_spacing`` as divides `horizon`.

    Raises
    ------
    ValueError
        If `horizon` is not > 0 or shorter than one output step, or
        horizon / output_spacing exceeds `MAX_OUTPUT_POINTS`.
    """
    horizon = as_positive_scalar(
        scenario.horizon if horizon is None else horizon, "horizon")
    spacing = scenario.output_spacing
    _check_output_step(horizon, spacing)
    steps = horizon / spacing
    if not steps <= MAX_OUTPUT_POINTS:
        raise ValueError(f"horizon: {horizon:g} s at output_spacing = "
                         f"{spacing:g} s gives {steps:.3g} output points, "
                         f"more than {MAX_OUTPUT_POINTS:,}; shorten horizon "
                         f"or raise output_spacing")
    return np.linspace(0.0, float(horizon), max(1, int(round(steps))) + 1)


def build_loop(scenario, controller="mrac"):
    """Build the tracking loop of a scenario and its initial state.

    Parameters
    ----------
    scenario : Scenario
        The set-up.
    controller : str or control.InputOutputSystem, optional
        See `mrac_control.twr.controller_blocks`. Default ``'mrac'``.

    Returns
    -------
    loop : control.InterconnectedSystem
        With ``scenario.robot`` set, robot A is `realistic_robot` and the
        loop also outputs `ROBOT_OUTPUTS` (true posture and velocities,
        wheel-speed commands), or, for a `DynamicRobot`, robot A is
        its cascade and the loop also outputs `DYNAMIC_OUTPUTS`.
    x0 : ndarray
        Initial state in the order of ``loop.state_labels``.
    """
    scenario = scenario.check()
    loop, blocks = loop_blocks(scenario, controller)
    return loop, loop_initial_state(loop, scenario, blocks)


def loop_blocks(scenario, controller="mrac"):
    """Return the tracking loop of a checked scenario and its controller.

    Returns
    -------
    loop : control.InterconnectedSystem
    blocks : ControllerBlocks
        The controller's blocks and initial state (see
        `loop_initial_state`).
    """
    blocks = controller_blocks(controller, scenario)
    if scenario.robot is None:
        if scenario.inner_loop is not None:
            raise ValueError("inner_loop: the kinematic robot A has no "
                             "measured velocities to close on; give the "
                             "scenario a robot (RobotOptions with a "
                             "time_constant, or a DynamicRobot)")
        loop = tracking_loop(*blocks.blocks, command=blocks.command)
    else:
        _check_inner_loop(scenario)
        robot_a, outputs = robot_a_block(scenario.robot)
        loop = tracking_loop(*blocks.blocks, robot_a=robot_a,
                             extra_outputs=outputs + inner_loop_outputs(
                                 scenario.inner_loop),
                             command=blocks.command)
    return loop, blocks


def _check_inner_loop(scenario):
    """Refuse a continuous inner loop that would close an algebraic loop."""
    inner = scenario.inner_loop
    robot = scenario.robot
    if (inner is not None and inner.kind == "pi"
            and isinstance(robot, RobotOptions)
            and robot.time_constant is None):
        raise ValueError("inner_loop: the 'pi' loop reads the measured "
                         "velocities directly, and a realistic robot without "
                         "a velocity lag outputs them directly from its "
                         "command (an algebraic loop); give the robot a "
                         "time_constant, or run it sampled (sample_time)")


def loop_initial_state(loop, scenario, blocks):
    """Return the initial state of `loop` for a checked scenario.

    `blocks` are the loop's `ControllerBlocks`; the scenario may be
    another run of the same design (other postures, initial gains,
    x_m(0)) than the one the loop was built for.
    """
    by_block = (blocks.initial_state if blocks.state_of is None
                else blocks.state_of(scenario))
    x0_a = (scenario.posture_a if scenario.robot is None
            else scenario.robot.initial_state(scenario.posture_a))
    return initial_state(loop, {"robot_a": x0_a,
                                "robot_b": scenario.posture_b, **by_block})


def loop_inputs(scenario, loop, timepts):
    """Return the loop's inputs on a time grid: u_b, r_b, then r."""
    u_b, r_b = scenario.velocities(timepts)
    nref = loop.ninputs - 2
    return np.vstack([u_b, r_b,
                      np.outer(scenario.r[:nref], np.ones_like(timepts))])


def _solver_options(method, rtol, atol, max_step):
    """Check the solver options; return the keywords of `mc.simulate`."""
    return {"method": as_solver_method(method, "method"),
            "rtol": as_tolerance(rtol, "rtol"),
            "atol": as_positive_scalar(atol, "atol"),
            "max_step": None if max_step is None
            else as_positive_scalar(max_step, "max_step")}


def _check_output_step(horizon, spacing):
    """Refuse a horizon shorter than one output step (every door)."""
    if horizon < spacing:
        raise ValueError(f"horizon: shorter than one output step "
                         f"(output_spacing = {spacing:g} s), got {horizon:g}")


def _check_horizon(scenario, horizon):
    horizon = as_positive_scalar(
        scenario.horizon if horizon is None else horizon, "horizon")
    _check_output_step(horizon, scenario.output_spacing)
    return horizon


def simulate(scenario, horizon=None, *, controller="mrac", engine=None,
             sample_time=None, guards=None, velocity_bound="auto",
             windup_factor="auto", method="RK45", rtol=DEFAULT_RTOL,
             atol=DEFAULT_ATOL, max_step=None, delay=0.0, quantization=None,
             discretization=None, time_limit=None):
    """Simulate robot A tracking robot B on the nonlinear kinematics.

    The loop of `build_loop` (robots, posture error of eq. 13, command
    block and controller) is integrated by `mrac_control.simulate` on
    the engine asked for (`control.input_output_response` by default). For the paper's MRAC we read the
    paper as :doc:`/paper_reading` does: initial gains ``eye(2, 3)``,
    reference input r = 0 (so K2 has no effect), x_m(0) = 0, unit
    learning rates; all are fields of the scenario.

    Parameters
    ----------
    scenario : Scenario, or list or tuple of Scenario
        E.g. `paper_scenario()`. Many scenarios run at once on the
        batch (`mrac_control.twr.batch.simulate_batch`, each run
        integrated as if alone, with the tolerances given here) and give
        a `BatchResponse`; the sampled options are then refused.
    horizon : float, optional
        Horizon (s); default ``scenario.horizon``. Outputs are sampled
        every ``scenario.output_spacing``.
    controller : str or control.InputOutputSystem, optional
        ``'mrac'`` (default), another registered name, or a block (for
        many scenarios, also one per scenario).
    engine : {'python', 'generated', 'compiled'}, optional
        For many scenarios one of the batch's, ``'auto'`` (the default
        there), ``'compiled_dopri'``, ``'compiled'``, ``'generated'``.
        For one, the engine of `mrac_control.simulate`: python-control (default),
        the loop's generated right-hand side, or that right-hand side
        compiled by numba, each under `scipy.integrate.solve_ivp` with
        `method`; the same guards on each. The sampled loop runs on
        python-control. The package's compiled integrator
        (``'compiled_dopri'``) runs in
        `mrac_control.twr.batch.simulate_batch`; see
        `mrac_control.sim.engines.ENGINES`.
    sample_time : float, optional
        Run the controller digitally every `sample_time` seconds, with
        its commands held between samples (`simulate_sampled`, the
        sampled mode of `mrac_control.simulate`). Default None:
        continuous.
    guards : mrac_control.Guards, optional
        What stops the run, as in `mrac_control.simulate`: the adaptive
        gains' bound (``'auto'``:
        `mrac_control.sim.guards.default_gain_bound` of the initial
        gains, 100 for the paper's), bounds by label, the step and
        wall-clock budgets (10,000 steps and no time limit by default; a
        stiff run stops with ``reason='steps'``) and ``on_divergence``:
        raise `mrac_control.DivergenceError` with ``.time``,
        ``.signal`` and ``.reason`` (default), or return the response up
        to that time with ``response.diverged`` True and the error in
        ``response.divergence``. When the wheels were saturated the
        error says so (``reason='windup'``). With `sample_time`, checked
        at every sample (see `simulate_sampled`). Default ``Guards()``.
    velocity_bound : 'auto', float or None, optional
        Stop when a commanded velocity :math:`|u_a|` or :math:`|r_a|`
        reaches it; ``'auto'``: `DEFAULT_VELOCITY_BOUND` (1e3); None:
        no bound. See `mrac_control.twr.guards`. With `sample_time`,
        checked at every sample (the held commands). ``guards.bounds``
        naming ``u_a`` or ``r_a`` overrides it.
    windup_factor : 'auto', float or None, optional
        With a wheel-speed limit, stop when a command exceeds this many
        times what the wheels can deliver (or the command at t = 0, if
        larger): saturation windup. ``'auto'``: `DEFAULT_WINDUP_FACTOR`
        (10); None: off. See `mrac_control.twr.velocity_bounds`.
    method : str or scipy.integrate.OdeSolver subclass, optional
        `scipy.integrate.solve_ivp` method, on every engine. Default
        ``'RK45'``.
    rtol, atol : float, optional
        Solver tolerances, finite and > 0 (rtol < 1). Defaults
        `mrac_control.sim.engines.DEFAULT_RTOL` (1e-6) and
        `DEFAULT_ATOL` (1e-9).
    max_step : float, optional
        Largest solver step, finite and > 0.
    delay, quantization, discretization : optional
        Measurement delay (samples), quantisation steps and the rule of
        the sampled law; see `simulate_sampled`. Need `sample_time`.
    time_limit : float, optional
        Limit (s) of the run's computing time, estimated before it
        starts from its steps (samples of `sample_time`, noise samples
        of the robot's ``noise_spacing``) as in
        `mrac_control.twr.run_cost.check_run_cost`; a run estimated
        beyond it is refused with a `mrac_control._budget.TimeBudgetError`
        (a `ValueError`) giving the step count and the estimate. Default
        None: `mrac_control._budget.DEFAULT_TIME_LIMIT` (600 s).

    Returns
    -------
    SimulationResponse or BatchResponse
        For many scenarios a `BatchResponse` (``.response(i)`` is run i
        as below). Outputs ``x_a, y_a, psi_a, x_b, y_b, psi_b, x_e, y_e, psi_e,
        u_a, r_a, u[0], u[1]``; states include the gains
        (``mrac_K1[j,i]``, ``mrac_K2[j,k]``). With ``scenario.robot``
        set, ``x_a, y_a, psi_a`` are robot A's *measured* posture and
        `ROBOT_OUTPUTS` follow (true posture ``x_a_true, ...``, true
        velocities, wheel-speed commands ``w_R, w_L``). Its ``scenario``
        is the checked scenario, its ``engine`` the engine. With
        `sample_time`, see `simulate_sampled`.

    Raises
    ------
    DivergenceError
        On divergence, when ``guards.on_divergence='raise'``.
    ValueError, TypeError
        For a bad scenario field, horizon (shorter than one output step)
        or option; for a reference beyond ``scenario.limits``
        (`check_reference_limits`: robot B's speed or turn rate above
        them; wheel speeds above the robot's limit only warn); for a run
        estimated beyond `time_limit`. The message names the argument.

    Examples
    --------
    >>> from mrac_control import twr
    >>> resp = twr.simulate(twr.paper_scenario(), horizon=2.0,
    ...                     guards=mc.Guards(gain_bound=50.0))
    >>> resp.diverged, resp.engine
    (False, 'python')
    """
    engine = as_engine("python" if engine is None else engine,
                       SIMULATE_ENGINES, "twr.simulate", hints=ELSEWHERE)
    if sample_time is not None or delay or quantization or discretization:
        if engine != "python":
            raise ValueError(f"engine: the sampled loop runs on "
                             f"python-control ('python'), got {engine!r}")
        if sample_time is None:
            raise ValueError("sample_time: needed for delay, quantization "
                             "or discretization")
        for label, value, default in (
                ("max_step", max_step, None),
                ("windup_factor", windup_factor, "auto")):
            if not (value is default or (isinstance(value, str)
                                         and value == default)):
                raise ValueError(f"{label}: not used by the sampled loop; "
                                 f"see simulate_sampled")
        return simulate_sampled(
            scenario, horizon, sample_time=sample_time, controller=controller,
            delay=delay, quantization=quantization,
            discretization=discretization, method=method, rtol=rtol,
            atol=atol, guards=guards, velocity_bound=velocity_bound,
            time_limit=time_limit)
    scenario = _as_scenario(scenario)
    guards = as_guards(guards)
    options = _solver_options(method, rtol, atol, max_step)
    horizon = _check_horizon(scenario, horizon)
    check_run_cost(scenario, horizon, max_steps=guards.max_steps,
                   method=options["method"], engine=engine,
                   time_limit=time_limit)
    check_reference_limits(scenario, horizon)
    velocity_bounds(None, velocity_bound, windup_factor)   # check them
    loop, x0 = build_loop(scenario, controller)
    timepts = time_points(scenario, horizon)
    U = loop_inputs(scenario, loop, timepts)
    wheels = wheel_limits(scenario)
    bounds = loop_command_bounds(loop, x0, U[:, 0], wheels, velocity_bound,
                                 windup_factor)
    bounds.update(guards.bounds or {})
    response = run_loop(loop, timepts, U, x0, engine=engine,
                        guards=replace(guards, bounds=bounds or None,
                                       on_divergence="flag"), **options)
    return restated_response(response, wheels, guards.on_divergence,
                             scenario=scenario)


def _as_scenario(scenario):
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected a Scenario, got "
                        f"{type(scenario).__name__}")
    return scenario.check()


def simulate_linear(scenario, horizon=None, *, guards=None, method="RK45",
                    rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL, max_step=None):
    """Simulate the MRAC on the linearised plant alone (eq. 19).

    The plant is `linearized_plant` at the scenario's operating point
    (u_b, r_a = r_b at t = 0), started at the scenario's initial posture
    error, closed with `create_mrac_iosystem`. Useful for theory checks:
    it is the system the Lyapunov argument of Sec. 3 is about.

    Parameters
    ----------
    scenario : Scenario
        The set-up.
    horizon : float, optional
        Horizon (s); default ``scenario.horizon``.
    guards : mrac_control.Guards, optional
        What stops the run, as in `simulate`. Default ``Guards()``.
    method : str, optional
        Method of `scipy.integrate.solve_ivp`, as in `simulate`.
    rtol, atol, max_step : float, optional
        Solver settings, as in `simulate`.

    Returns
    -------
    SimulationResponse
        Outputs ``x[0..2]`` (x_e, y_e, psi_e), ``xm[0..2]``, ``u[0..1]``;
        the gains are the states ``mrac_K1[j,i]``, ``mrac_K2[j,k]``; its
        ``scenario`` is the checked scenario.

    Raises
    ------
    DivergenceError
        On divergence, when ``guards.on_divergence='raise'``.
    ValueError, TypeError
        For a bad scenario field, horizon or option.

    Examples
    --------
    >>> from mrac_control import twr
    >>> resp = twr.simulate_linear(twr.paper_scenario(), horizon=1.0)
    >>> resp.output_labels[:3]
    ['x[0]', 'x[1]', 'x[2]']
    """
    scenario = _as_scenario(scenario)
    guards = as_guards(guards)
    options = _solver_options(method, rtol, atol, max_step)
    _check_horizon(scenario, horizon)
    plant = linearized_plant(*scenario.operating_point())
    refmodel = reference_model(scenario.Am, scenario.Bm)
    law, loop = create_mrac_iosystem(
        plant, refmodel, scenario.Q, K1_0=scenario.K1_0, K2_0=scenario.K2_0,
        gamma_x=scenario.gamma_x, gamma_r=scenario.gamma_r,
        law_options=scenario.law_options)
    x0 = initial_state(loop, {plant.name: scenario.initial_error(),
                              refmodel.name: scenario.xm0})
    timepts = time_points(scenario, horizon)
    U = np.outer(scenario.r, np.ones_like(timepts))
    response = run_loop(loop, timepts, U, x0, guards=guards, **options)
    return response.replace(scenario=scenario)
