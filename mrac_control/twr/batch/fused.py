"""The tracking loop as one IO system with a generated rhs."""

import control as ct
import numpy as np

from ...blocks.gains import gain_layout
from ...sim.guards import gain_bound_value, guarded_response
from ...kernel.kernel import _FIRST_HORIZON
from ..simulate import build_loop, loop_inputs, time_points
from ...engine.codegen import LoopCode
from ..._validation import as_solver_method
from .simulate import batch_guards, check_options, guard_bounds
from ..guards import (loop_command_bounds, restated_response,
                      velocity_bounds, wheel_limits)
from ...engine.response import compiled_module, direct_response
from ...sim.engines import DEFAULT_ATOL, DEFAULT_RTOL, as_engine
from ...sim.response import ELSEWHERE

__all__ = ["fused_loop", "simulate_fused", "FUSED_ENGINES"]

#: The engines of `simulate_fused` (names of
#: `mrac_control.sim.engines.ENGINES`); `fused_loop` takes all but
#: ``'python'``.
FUSED_ENGINES = ("auto", "python", "generated", "compiled")


def _fused(scenario, controller, name, engine):
    if not isinstance(name, str):
        raise TypeError(f"name: expected a str, got {type(name).__name__}")
    scenario = scenario.check()
    loop, x0 = build_loop(scenario, controller)
    code = LoopCode(loop)
    module = code.module(compiled_module(code, engine))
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


def _gain_bounds(loop, x0, gain_bound):
    """The gain bound of `loop`'s adaptive gains, by state label."""
    gains = gain_layout(loop)
    value = gain_bound_value(gain_bound, np.asarray(x0)[gains])
    if value is None:
        return {}
    return {label: value for label, gain in zip(loop.state_labels, gains)
            if gain}


def fused_loop(scenario, controller="mrac", *, name="twr_loop",
               engine="auto"):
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
    engine : {'auto', 'generated', 'compiled'}, optional
        Evaluate the generated code in Python (``'generated'``),
        compiled by numba (``'compiled'``), or compiled when it can be
        (``'auto'``, default).

    Returns
    -------
    sys : control.NonlinearIOSystem
        The fused loop.
    x0 : ndarray
        Initial state, in the order of ``sys.state_labels``.
    """
    engine = as_engine(engine, ("auto", "generated", "compiled"),
                       "fused_loop")
    sys_, x0, *_ = _fused(scenario, controller, name, engine)
    return sys_, x0


def simulate_fused(scenario, horizon=None, *, controller="mrac",
                   method="RK45", rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL,
                   max_step=None, guards=None, velocity_bound="auto",
                   windup_factor="auto", engine="auto"):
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
        `scipy.integrate.solve_ivp` method, on every engine. Default
        ``'RK45'``.
    rtol, atol : float, optional
        Solver tolerances. Defaults
        `mrac_control.sim.engines.DEFAULT_RTOL` (1e-6) and
        `DEFAULT_ATOL` (1e-9), as `twr.simulate`.
    max_step : float, optional
        Largest solver step.
    guards : mrac_control.Guards, optional
        What stops the run, as in `twr.simulate`; default ``Guards()``.
        A number as ``state_bound`` is refused, and one as
        ``max_wall_time`` unless ``engine='python'``
        (`mrac_control.twr.batch.simulate.batch_guards`).
    velocity_bound, windup_factor : optional
        Bounds on the commanded velocities, as in `twr.simulate` (the
        same defaults; a run whose commands start at their bound is
        refused, a stop with saturated wheels is ``reason='windup'``).
    engine : {'auto', 'python', 'generated', 'compiled'}, optional
        ``'generated'`` and ``'compiled'`` integrate the generated
        right-hand side, in Python or compiled by numba, with
        `scipy.integrate.solve_ivp` itself, interpolating the inputs as
        python-control does; ``'auto'`` (default) is ``'compiled'`` when
        the loop compiles, else ``'generated'``; ``'python'`` runs the
        fused system (its generated right-hand side, in Python) through
        python-control's own driver (`mrac_control.guarded_response`),
        the reference. See `mrac_control.sim.engines.ENGINES`.

    Returns
    -------
    SimulationResponse
        As `twr.simulate`, with ``scenario``, ``diverged`` and
        ``divergence``.
    """
    engine = as_engine(engine, FUSED_ENGINES, "simulate_fused",
                       hints=ELSEWHERE)
    method = as_solver_method(method, "method")
    guards = batch_guards(guards, wall_time=engine == "python")
    rtol, atol, max_step, gain_bound, max_steps = check_options(
        rtol, atol, max_step, guards.gain_bound, guards.max_steps,
        guards.on_divergence, "auto")
    sys_, x0, code, module, scenario, loop = _fused(
        scenario, controller, "twr_loop",
        "generated" if engine == "python" else engine)
    velocity_bounds(None, velocity_bound, windup_factor)   # check them
    timepts = time_points(scenario, horizon)
    U = loop_inputs(scenario, loop, timepts)
    wheels = wheel_limits(scenario)
    bounds = guard_bounds(loop, guards, loop_command_bounds(
        loop, x0, U[:, 0], wheels, velocity_bound, windup_factor))
    if engine == "auto":
        engine = "compiled" if code.jit else "generated"
    if engine == "python":
        kwargs = {"rtol": rtol, "atol": atol}
        if np.isfinite(max_step):
            kwargs["max_step"] = max_step
        # the fused system declares no gains: bound the loop's by label
        bounds = {**_gain_bounds(loop, x0, gain_bound), **bounds}
        response = guarded_response(
            sys_, timepts, U, x0, gain_bound=None, bounds=bounds or None,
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
