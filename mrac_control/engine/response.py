"""python-control's `input_output_response` on generated code."""

import control as ct
import numpy as np

from ..sim.engines import DEFAULT_ATOL, DEFAULT_RTOL, as_engine
from ..sim.guards import ON_DIVERGENCE, checked_bounds, start_outside_error
from ..sim.results import SimulationResponse
from ..sim.inputs import as_initial_state, as_inputs, as_timepts
from .codegen import LoopCode, compiling
from .runners import (bound_of, check_options, run_error, solve_run,
                       watched_states)

__all__ = ["input_output_response", "direct_response", "compiled_module"]


def direct_response(code, module, theta, x0, U, timepts, *, rtol, atol,
                    max_step, gain_bound, max_steps, on_divergence,
                    method="RK45", sysname=None, signal_bounds=None,
                    engine="generated"):
    """Integrate a generated loop with solve_ivp; a SimulationResponse.

    The response has the loop's labels, `engine` and ``nfev``; a
    diverged run ends at its stop, with its ``divergence``, as
    `guarded_response`'s does.
    """
    watch, bounds = watched_states(code, gain_bound, np.asarray(x0)[None],
                                   signal_bounds)
    sig = np.zeros(module.NSIG)
    name = sysname or code.loop.name
    # the compiled module's functions compile on their first call here
    with compiling(module, "rhs", name):
        if watch.size:
            # a state or an output already at its bound: refused before
            # the run, as the python-control engine refuses it
            start = np.asarray(x0, dtype=float)
            if np.any(watch >= start.size):
                y0 = np.zeros(len(code.output_labels))
                module.out_fn(float(timepts[0]), start, U[:, 0], theta, y0,
                              sig)
                start = np.concatenate([start, y0])
            over = np.flatnonzero(~(np.abs(start[watch]) < bounds[0]))
            if over.size:
                k = int(watch[over[0]])
                labels = code.state_labels + code.output_labels
                raise start_outside_error(labels[k], start[k],
                                          bounds[0, over[0]], signal_bounds)
        states, status, t_stop, which, nfev = solve_run(
            module, x0, theta, U, timepts, rtol, atol, max_step, watch,
            bounds[0], max_steps, method)
    keep = ~np.isnan(states).any(axis=0)
    outputs = np.empty((len(code.output_labels), int(keep.sum())))
    for k, i in enumerate(np.flatnonzero(keep)):
        module.out_fn(timepts[i], states[:, i], U[:, i], theta, outputs[:, k],
                      sig)
    error = run_error(status, which, t_stop,
                      code.state_labels + code.output_labels, states,
                      bound=bound_of(which, watch, bounds[0]),
                      max_steps=max_steps, t0=float(timepts[0]))
    response = SimulationResponse(
        timepts[keep], outputs, states[:, keep], U[:, keep],
        output_labels=code.output_labels, state_labels=code.state_labels,
        input_labels=code.input_labels, sysname=name,
        title=f"Input/output response for {name}", return_x=True,
        issiso=len(code.input_labels) == 1 and len(code.output_labels) == 1,
        engine=engine, divergence=error, nfev=nfev)
    if error is not None and on_divergence == "raise":
        raise error
    return response


def compiled_module(code, engine):
    """Whether `engine` ('auto', 'generated', 'compiled') runs `code`
    compiled; an `ImportError` naming ``engine`` if it cannot."""
    if engine == "compiled" and not code.jit:
        from ..kernel.jit import NUMBA

        raise ImportError(
            "engine: 'compiled' needs numba (pip install numba)" if not NUMBA
            else "engine: 'compiled' needs a loop of kernel blocks (a block "
                 "is not one); use engine='generated'")
    return code.jit if engine == "auto" else engine == "compiled"


def input_output_response(sys, timepts, inputs=0.0, initial_state=0.0,
                          params=None, *, method="RK45", rtol=DEFAULT_RTOL,
                          atol=DEFAULT_ATOL, max_step=None, gain_bound=None,
                          max_steps="auto", on_divergence="raise",
                          engine="auto", bounds=None):
    """Simulate any interconnected system on generated code.

    The same call and result as `control.input_output_response` for a
    `control.InterconnectedSystem` whose blocks are kernel blocks
    (`mrac_control.kernel`: every law, reference model, plant and source
    of this package) or state-space systems: its right-hand side is
    generated from the blocks' own equations and integrated with
    `scipy.integrate.solve_ivp` (the ``'generated'`` and ``'compiled'``
    engines of `mrac_control.sim.engines.ENGINES`). Other blocks run in
    Python through their own functions.

    Parameters
    ----------
    sys : control.InterconnectedSystem
        The loop, e.g. `mrac_control.create_mrac_iosystem`'s.
    timepts : array_like
        Strictly increasing output times.
    inputs : float or array_like, optional
        The loop's inputs (a scalar or one row per input), interpolated
        linearly between the time points as python-control does.
    initial_state : float or array_like, optional
        As `mrac_control.simulate`'s (an array in the order of
        ``sys.state_labels``, or a dict of block name to initial state).
    params : dict, optional
        Parameters overriding the blocks' (as python-control's).
    method : str, optional
        `solve_ivp` method. Default ``'RK45'``.
    rtol, atol, max_step : float, optional
        Solver options; defaults `DEFAULT_RTOL`, `DEFAULT_ATOL`, none.
    gain_bound : 'auto', float or None, optional
        Stop when an adaptive gain reaches this bound (``'auto'``: 100
        times the largest initial gain, at least 100). Default None.
    max_steps : 'auto', int or None, optional
        Budget of step attempts; default 10,000.
    on_divergence : {'raise', 'flag'}, optional
        Raise `DivergenceError` (default) or flag the response.
    engine : {'auto', 'generated', 'compiled'}, optional
        The right-hand side in Python (``'generated'``), compiled by
        numba (``'compiled'``), or compiled when it can be (``'auto'``,
        default).
    bounds : dict, optional
        Further bounds by state or output label, as in
        `guarded_response`.

    Returns
    -------
    SimulationResponse
        With ``diverged``, ``divergence``, ``engine`` and ``nfev``.
    """
    if not isinstance(sys, ct.InterconnectedSystem):
        raise TypeError(f"sys: expected a control.InterconnectedSystem, got "
                        f"{type(sys).__name__}")
    if not ct.isctime(sys, strict=False) or sys.dt not in (0, None):
        raise ValueError(f"sys: must be continuous-time, got dt={sys.dt}")
    if on_divergence not in ON_DIVERGENCE:
        raise ValueError(f"on_divergence: must be one of {ON_DIVERGENCE}, "
                         f"got {on_divergence!r}")
    rtol, atol, max_step, gain_bound, max_steps = check_options(
        rtol, atol, max_step, gain_bound, max_steps, on_divergence, "auto")
    timepts = as_timepts(timepts)
    x0 = as_initial_state(initial_state, sys)
    U = as_inputs(inputs, sys.ninputs, timepts)
    if params is not None and not isinstance(params, dict):
        raise TypeError(f"params: expected a dict, got "
                        f"{type(params).__name__}")
    engine = as_engine(engine, ("auto", "generated", "compiled"),
                       "input_output_response")
    code = LoopCode(sys)
    compiled = compiled_module(code, engine)
    module = code.bind_params(code.module(compiled), params)
    theta = code.theta(params, float(timepts[-1]))
    return direct_response(code, module, theta, x0, U, timepts, rtol=rtol,
                           atol=atol, max_step=max_step,
                           gain_bound=gain_bound, max_steps=max_steps,
                           on_divergence=on_divergence, method=method,
                           signal_bounds=checked_bounds(
                               bounds, code.state_labels, code.output_labels),
                           engine="compiled" if compiled else "generated")
