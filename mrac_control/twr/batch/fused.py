"""The tracking loop as one IO system with a generated rhs."""

import control as ct
import numpy as np

from ...sim.guards import guarded_response
from ...kernel.kernel import _FIRST_HORIZON
from ..simulate import build_loop, loop_inputs, time_points
from ...engine.codegen import LoopCode
from .simulate import batch_guards, check_options, guard_bounds
from ..guards import (loop_command_bounds, restated_response,
                      velocity_bounds, wheel_limits)
from ...engine.response import direct_response

__all__ = ["fused_loop", "simulate_fused", "DRIVERS"]

#: Ways `simulate_fused` integrates the fused system.
DRIVERS = ("direct", "input_output_response")


def _module(code, jit):
    if jit is not None and not isinstance(jit, bool):
        raise TypeError(f"jit: expected None or a bool, got "
                        f"{type(jit).__name__}")
    if jit and not code.jit:
        raise ImportError("jit: True needs numba and a loop of kernel "
                          "blocks")
    return code.module(code.jit if jit is None else jit)


def _fused(scenario, controller, name, jit):
    if not isinstance(name, str):
        raise TypeError(f"name: expected a str, got {type(name).__name__}")
    scenario = scenario.check()
    loop, x0 = build_loop(scenario, controller)
    code = LoopCode(loop)
    module = _module(code, jit)
    cache = {}

    def theta(params, t):
        key = id(params)
        if cache.get("key") != key or t > cache["horizon"]:
            horizon = max(_FIRST_HORIZON, 2.0 * t, scenario.horizon)
            cache.update(key=key, horizon=horizon,
                         theta=code.theta(params, horizon), params=params)
        return cache["theta"]

    sig = np.zeros(module.NSIG)

    def updfcn(t, z, u, params):
        dz = np.zeros(z.size)
        module.rhs(t, np.asarray(z, float), np.asarray(u, float),
                   theta(params, t), dz, sig)
        return dz

    def outfcn(t, z, u, params):
        y = np.zeros(loop.noutputs)
        module.out_fn(t, np.asarray(z, float), np.asarray(u, float),
                      theta(params, t), y, sig)
        return y

    sys_ = ct.nlsys(updfcn, outfcn, name=name, inputs=code.input_labels,
                    outputs=code.output_labels, states=code.state_labels,
                    params=dict(loop.params))
    return sys_, x0, code, module, scenario, loop


def fused_loop(scenario, controller="mrac", *, name="twr_loop", jit=None):
    """Create the tracking loop as one fused `control.nlsys`.

    The system has the inputs, outputs and state names of the loop of
    `mrac_control.twr.build_loop` -- it *is* that loop, with the
    right-hand side generated from its blocks' equations
    (`mrac_control.kernel`) instead of walking the block diagram, which
    calls every block's output function several times per evaluation.
    Every scenario `twr.simulate` accepts works (realistic robot,
    modifications, features, time-varying velocities).

    Parameters
    ----------
    scenario : Scenario
        The set-up.
    controller : str or control.InputOutputSystem, optional
        As in `twr.simulate`. Default ``'mrac'``.
    name : str, optional
        System name; default ``'twr_loop'`` like `tracking_loop`.
    jit : bool, optional
        Evaluate the compiled code (True), the plain Python one (False),
        or compiled when possible (None, default).

    Returns
    -------
    sys : control.NonlinearIOSystem
        The fused loop.
    x0 : ndarray
        Initial state, in the order of ``sys.state_labels``.
    """
    sys_, x0, *_ = _fused(scenario, controller, name, jit)
    return sys_, x0


def simulate_fused(scenario, horizon=None, *, controller="mrac",
                   method="RK45",
                   rtol=1e-6, atol=1e-9, max_step=None, guards=None,
                   velocity_bound="auto", windup_factor="auto", jit=None,
                   driver="direct"):
    """Simulate a scenario on the fused loop (like `twr.simulate`).

    Same call and result as `mrac_control.twr.simulate`: the response
    has the same signal and state names, times and values to solver
    tolerance.

    Parameters
    ----------
    scenario : Scenario
        The set-up.
    horizon : float, optional
        Horizon (s); default ``scenario.horizon``; outputs every
        ``scenario.output_spacing``.
    controller : str or control.InputOutputSystem, optional
        As in `twr.simulate`.
    method : str, optional
        `scipy.integrate.solve_ivp` method. Default ``'RK45'``.
    rtol, atol : float, optional
        Solver tolerances. Defaults 1e-6 and 1e-9 (as `twr.simulate`).
    max_step : float, optional
        Largest solver step.
    guards : mrac_control.Guards, optional
        What stops the run, as in `twr.simulate`; default ``Guards()``.
        A number as ``state_bound`` is refused, and one as
        ``max_wall_time`` unless ``driver='input_output_response'``
        (`mrac_control.twr.batch.simulate.batch_guards`).
    velocity_bound, windup_factor : optional
        Bounds on the commanded velocities, as in `twr.simulate` (the
        same defaults; a run whose commands start at their bound is
        refused, a stop with saturated wheels is ``reason='windup'``).
    jit : bool, optional
        See `fused_loop`.
    driver : {'direct', 'input_output_response'}, optional
        ``'direct'`` (default) integrates the generated right-hand side
        with `scipy.integrate.solve_ivp` itself, interpolating the
        inputs as python-control does; ``'input_output_response'`` runs
        the fused system through python-control's driver
        (`mrac_control.guarded_response`), the reference.

    Returns
    -------
    SimulationResponse
        As `twr.simulate`, with ``scenario``, ``diverged`` and
        ``divergence``.
    """
    if driver not in DRIVERS:
        raise ValueError(f"driver: expected one of {DRIVERS}, got "
                         f"{driver!r}")
    guards = batch_guards(guards,
                          wall_time=driver == "input_output_response")
    rtol, atol, max_step, gain_bound, max_steps = check_options(
        rtol, atol, max_step, guards.gain_bound, guards.max_steps,
        guards.on_divergence, "auto")
    sys_, x0, code, module, scenario, loop = _fused(
        scenario, controller, "twr_loop", jit)
    velocity_bounds(None, velocity_bound, windup_factor)   # check them
    timepts = time_points(scenario, horizon)
    U = loop_inputs(scenario, loop, timepts)
    wheels = wheel_limits(scenario)
    bounds = guard_bounds(loop, guards, loop_command_bounds(
        loop, x0, U[:, 0], wheels, velocity_bound, windup_factor))
    engine = "compiled" if code.jit and jit is not False else "generated"
    if driver == "input_output_response":
        kwargs = {"rtol": rtol, "atol": atol}
        if np.isfinite(max_step):
            kwargs["max_step"] = max_step
        response = guarded_response(
            sys_, timepts, U, x0, gain_bound=gain_bound, bounds=bounds or None,
            max_steps=max_steps, max_wall_time=guards.max_wall_time,
            on_divergence="flag", solve_ivp_method=method,
            solve_ivp_kwargs=kwargs)
        response = response.replace(engine=engine)
    else:
        theta = code.theta({}, float(timepts[-1]))
        response = direct_response(
            code, module, theta, x0, U, timepts, rtol=rtol, atol=atol,
            max_step=max_step, gain_bound=gain_bound, max_steps=max_steps,
            on_divergence="flag", method=method, sysname="twr_loop",
            engine=engine, signal_bounds=bounds)
    return restated_response(response, wheels, guards.on_divergence,
                             scenario=scenario)
