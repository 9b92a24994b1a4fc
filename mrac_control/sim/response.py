"""One simulation service for any loop of blocks, on three engines.

`simulate` runs a python-control system, a loop of the package's blocks
or a user's, on the engine asked for:

- ``'python'``: `control.input_output_response` (every block's own
  Python functions), guarded by `guarded_response`;
- ``'generated'``: one right-hand side generated from the blocks'
  equations (`mrac_control.kernel`), in Python, integrated by
  `scipy.integrate.solve_ivp`;
- ``'compiled'``: the same right-hand side compiled by numba, still
  integrated by `scipy.integrate.solve_ivp` (any of its methods). The
  package's compiled Dormand-Prince integrator (``'compiled_dopri'``)
  runs many runs at once, in `mrac_control.twr.batch.simulate_batch`.

The names are those of `mrac_control.sim.engines.ENGINES`, the one
vocabulary of every door.

A `SampledSystem` (a continuous plant under a discrete controller, see
`sampled_system`) runs in the sampled mode of the ``'python'`` engine:
the plant integrated by `scipy.integrate.solve_ivp` between the samples,
the controller's own update at each sample.

The three take the same arguments, with python-control 0.10's names,
and the same `Guards`; the same run gives the same response (to the
solver tolerance) and the same `DivergenceError` (reason, signal, time)
on each. The default tolerances are one pair for every engine,
`DEFAULT_RTOL` and `DEFAULT_ATOL` (tighter than `solve_ivp`'s own
defaults of 1e-3 and 1e-6, so that the engines agree).
"""

import functools
from dataclasses import dataclass, replace
from typing import Optional

import control as ct
import numpy as np

from .params import check_params
from .._validation import as_budget, as_positive_scalar, as_solver_method
from .engines import DEFAULT_ATOL, DEFAULT_RTOL, ENGINES, as_engine
from .guards import (DEFAULT_MAX_STEPS, DEFAULT_MAX_WALL_TIME,
                         ON_DIVERGENCE, guarded_response)
from ..blocks.concurrent import HistoryStack
from ..blocks.gains import gain_layout, response_gain_blocks
from .history import concurrent_law, concurrent_response
from .inputs import as_initial_state, as_timepts
from .results import SimulationResponse
from .sampled import SampledSystem, simulate_sampled

__all__ = ["simulate", "Guards", "ENGINES", "SIMULATE_ENGINES",
           "DEFAULT_RTOL", "DEFAULT_ATOL"]

#: The engines of `simulate` (and `mrac_control.twr.simulate`), names of
#: `ENGINES`.
SIMULATE_ENGINES = ("python", "generated", "compiled")


@dataclass(frozen=True)
class Guards:
    """What stops a run early, the same on every engine.

    The parameters are its fields; each is checked on construction.

    Parameters
    ----------
    gain_bound : 'auto', float or None, optional
        Bound > 0 on every adaptive gain (the states
        `mrac_control.gain_layout` flags). Default ``'auto'``:
        `mrac_control.sim.guards.default_gain_bound` of the initial
        gains; None: unbounded.
    bounds : dict, optional
        Further bounds by state or output label, e.g. ``{'x[0]': 1e3}``
        (outputs are evaluated at every accepted solver step; in a
        sampled loop, states and the controller's outputs, the commands
        as written, at every sample).
    state_bound : 'auto', float or None, optional
        Bound > 0 on every state that neither `gain_bound` nor `bounds`
        bounds. Default ``'auto'``: none on the continuous engines (the
        solver's failure and the step budget stop those),
        `mrac_control.sim.sampled.DEFAULT_SAMPLED_STATE_BOUND` (1e8) in
        a sampled loop, whose states are only checked at the samples;
        None: none.
    max_steps : 'auto', int or None, optional
        Budget of accepted solver steps; ``'auto'``:
        `mrac_control.sim.guards.DEFAULT_MAX_STEPS` (10,000); None: no
        budget. A run that needs more stops with ``reason='steps'``.
        A sampled loop has no step budget (``'auto'`` or None there).
    max_wall_time : 'auto', float or None, optional
        Wall-clock budget (s) of the ``'python'`` engine (checked at
        every sample in a sampled loop); default
        ``'auto'``: `mrac_control.sim.guards.DEFAULT_MAX_WALL_TIME`
        (none). The generated engines refuse a number.
    on_divergence : {'raise', 'flag'}, optional
        Raise `DivergenceError` (default), or return the response up to
        the stop with ``diverged`` True and the error in ``divergence``.

    Examples
    --------
    >>> mc.Guards(gain_bound=50.0).max_steps
    'auto'
    >>> mc.Guards(bounds={'u_a': 1e3}, on_divergence='flag').bounds
    {'u_a': 1000.0}
    """

    gain_bound: object = "auto"
    bounds: Optional[dict] = None
    state_bound: object = "auto"
    max_steps: object = "auto"
    max_wall_time: object = "auto"
    on_divergence: str = "raise"

    def __post_init__(self):
        if self.gain_bound is not None and not (
                isinstance(self.gain_bound, str) and self.gain_bound == "auto"):
            as_positive_scalar(self.gain_bound, "gain_bound")
        if self.bounds is not None and not isinstance(self.bounds, dict):
            raise TypeError(f"bounds: expected a dict of signal label to "
                            f"bound, got {type(self.bounds).__name__}")
        for label, bound in (self.bounds or {}).items():
            as_positive_scalar(bound, f"bounds[{label!r}]")
        as_budget(self.state_bound, "state_bound", None)
        as_budget(self.max_steps, "max_steps", DEFAULT_MAX_STEPS,
                  integer=True)
        as_budget(self.max_wall_time, "max_wall_time", DEFAULT_MAX_WALL_TIME)
        if self.on_divergence not in ON_DIVERGENCE:
            raise ValueError(f"on_divergence: must be one of {ON_DIVERGENCE},"
                             f" got {self.on_divergence!r}")


#: Where the engines that `simulate` does not run do run.
ELSEWHERE = {
    "compiled_dopri": "the compiled integrator runs many runs at once in "
                      "mrac_control.twr.batch.simulate_batch",
    "auto": "name the engine: 'compiled' is the fastest here",
}


def as_guards(guards):
    """``Guards()`` for None; a `TypeError` naming ``guards`` for another
    type."""
    if guards is None:
        return Guards()
    if not isinstance(guards, Guards):
        raise TypeError(f"guards: expected a mrac_control.Guards, got "
                        f"{type(guards).__name__}")
    return guards


def _with_state_bound(sys, guards):
    """Guards whose `state_bound` is spelled out in `bounds` (by label)."""
    bound = guards.state_bound
    if bound is None or isinstance(bound, str):
        return guards
    if not isinstance(sys, ct.InputOutputSystem):
        raise TypeError(f"sys: expected a control system or a "
                        f"SampledSystem, got {type(sys).__name__}")
    gains = (gain_layout(sys) if guards.gain_bound is not None
             else np.zeros(sys.nstates, dtype=bool))
    bounds = {label: float(bound) for label, gain in
              zip(sys.state_labels, gains) if not gain}
    bounds.update(guards.bounds or {})
    return replace(guards, bounds=bounds, state_bound=None)


def _records_gains(run):
    """Record in `run`'s response the gains its system declares.

    ``info['gains']`` (see `mrac_control.blocks.gains.gain_blocks`), so that
    `mrac_control.gain_trajectories` reads the declared states whatever
    their names, and no undeclared state for its name.
    """
    @functools.wraps(run)
    def simulate(sys, *args, **kwargs):
        response = run(sys, *args, **kwargs)
        block = sys.controller if isinstance(sys, SampledSystem) else sys
        if not isinstance(response, SimulationResponse) \
                or "gains" in response.info \
                or not isinstance(block, ct.InputOutputSystem):
            return response
        gains = response_gain_blocks(response, block)
        if not gains and block is not sys:
            return response     # a sampled loop's controller not found
        # recorded even when empty: no state is then read as a gain
        return SimulationResponse.from_response(response,
                                                extra={"gains": gains})
    return simulate


@_records_gains
def simulate(sys, timepts, inputs=0.0, initial_state=None, params=None, *,
             engine="python", guards=None, method="RK45", rtol=DEFAULT_RTOL,
             atol=DEFAULT_ATOL, max_step=None):
    """Simulate a system on one of three engines, guarded.

    .. math::

        \\dot x = f(t, x, u(t); \\theta), \\quad y = g(t, x, u(t); \\theta),
        \\qquad x(t_0) = x_0

    with u interpolated linearly between `timepts` (as
    `control.input_output_response`), until the last time point or the
    first stop of `guards`. A `SampledSystem` (`sampled_system`) runs in
    the sampled mode: the controller at every sample
    :math:`t_k = k T_s` from t = 0, its commands held while the plant is
    integrated to the next sample.

    Parameters
    ----------
    sys : control.NonlinearIOSystem or SampledSystem
        The system; for the generated engines a
        `control.InterconnectedSystem` (a loop of blocks).
    timepts : array_like
        Strictly increasing output times; a sampled loop's start at 0
        and its horizon is the last (a time within 1e-9 sample times of
        a sample instant is taken at the instant, with the controller's
        outputs of that sample).
    inputs : float, array_like or callable, optional
        The system's inputs: a scalar or one row per input. Default 0.
        A sampled loop's are its ``input_labels`` (the exogenous
        signals), also as one constant vector or a function of time
        returning one.
    initial_state : None, dict or array_like, optional
        None (default): every block's own initial state (an adaptive
        law's initial gains, see `mrac_control.initial_state`); a dict:
        block name -> initial state, the others at their own; an array:
        the whole state, in ``sys.state_labels`` order. A sampled loop's
        dict has the keys ``'plant'`` and ``'controller'``, each an
        array or a dict of its blocks; its array stacks the plant's
        state then the controller's.
    params : dict, optional
        Parameters of the blocks, as python-control's ``params``: they
        reach every block on every engine. A name that no block declares
        in its own ``params`` is refused (`mrac_control.sim.params`), so
        a misspelt one is not ignored. For a loop whose law records
        a concurrent-learning stack, ``'cl_stack'`` may be the stack to
        continue from (``response.history`` of an earlier run; default
        an empty stack).
    engine : {'python', 'generated', 'compiled'}, optional
        Default ``'python'`` (`control.input_output_response`; a sampled
        loop runs on it only). ``'generated'``: the loop's right-hand
        side generated from its blocks' equations; ``'compiled'``: that
        right-hand side compiled by numba (it needs numba and a loop of
        kernel blocks); both under `scipy.integrate.solve_ivp`, as
        ``'python'``. See `mrac_control.sim.engines.ENGINES`; the
        package's compiled integrator (``'compiled_dopri'``) runs in
        `mrac_control.twr.batch.simulate_batch`. A loop
        with a concurrent-learning law (`mrac_control.concurrent_learning`)
        runs on ``'python'`` only, in segments between the law's sample
        instants, each offering a point to the stack.
    guards : Guards, optional
        What stops the run; default ``Guards()`` (the safe defaults).
    method : str, optional
        `scipy.integrate.solve_ivp` method, on every engine of
        `simulate`. Default ``'RK45'``.
    rtol, atol : float, optional
        Solver tolerances, the same on every engine. Defaults
        `DEFAULT_RTOL` (1e-6) and `DEFAULT_ATOL` (1e-9).
    max_step : float, optional
        Largest solver step; default none.

    Returns
    -------
    SimulationResponse
        With the system's labels; its ``engine``, ``diverged`` and
        ``divergence``, and the engine's counts (``steps`` on
        ``'python'``, ``nfev`` on the generated engines); for a
        concurrent-learning law its ``history``, the final stack; its
        ``info['gains']`` the gain matrices the system's blocks declare
        (`mrac_control.blocks.gains.gain_blocks`), which
        `mrac_control.gain_trajectories` reads. A
        sampled loop's: outputs = plant outputs (continuous) then
        controller outputs (held); states = plant states then controller
        states (held); inputs = the exogenous inputs; its ``samples`` a
        `control.TimeResponseData` at the samples (inputs = what the
        controller read, outputs = what it wrote, commands after
        quantisation, states = its state at each sample).

    Raises
    ------
    DivergenceError
        When a guard stops the run and ``guards.on_divergence='raise'``.
    ValueError, TypeError
        For a bad argument, an unknown engine, or a guard the engine
        cannot apply; the message names it.

    Examples
    --------
    >>> plant = ct.ss([[0, 1], [0, -1]], [[0], [16]], np.eye(2), 0)
    >>> ref = mc.reference_model([[0, 1], [-4, -4]], [[0], [4]])
    >>> law, clsys = mc.create_mrac_iosystem(
    ...     plant, ref, state_signals=['y[0]', 'y[1]'],
    ...     input_signals=['u[0]'])
    >>> T = np.linspace(0, 10, 101)
    >>> a = mc.simulate(clsys, T, 1.0)
    >>> b = mc.simulate(clsys, T, 1.0, engine='generated')
    >>> bool(np.allclose(a.states, b.states, atol=1e-4))
    True

    A sampled loop: the integrator x' = u under u[k] = -2 x[k], every
    0.1 s, so that x[k+1] = 0.8 x[k]:

    >>> integrator = ct.ss(0, 1, 1, 0, inputs='u', outputs='y', name='p')
    >>> gain = ct.ss([], [], [], -2.0, inputs='y', outputs='u', dt=0.1)
    >>> resp = mc.simulate(mc.sampled_system(integrator, gain),
    ...                    np.linspace(0, 1, 11), 0.0, [1.0])
    >>> round(float(resp.states[0, -1]), 6) == round(0.8 ** 10, 6)
    True
    """
    guards = as_guards(guards)
    as_engine(engine, SIMULATE_ENGINES, "mc.simulate",
              hints=ELSEWHERE)
    method = as_solver_method(method, "method")
    if params is not None and not isinstance(params, dict):
        raise TypeError(f"params: expected a dict, got "
                        f"{type(params).__name__}")
    check_params(sys, params)
    rtol = as_positive_scalar(rtol, "rtol")
    atol = as_positive_scalar(atol, "atol")
    if isinstance(sys, SampledSystem):
        if engine != "python":
            raise ValueError(f"engine: a sampled loop runs on 'python' "
                             f"only, got {engine!r}")
        ivp = {"method": method, "rtol": rtol, "atol": atol}
        if max_step is not None:
            ivp["max_step"] = as_positive_scalar(max_step, "max_step")
        return simulate_sampled(sys, timepts, inputs, initial_state, params,
                                guards, ivp)
    guards = _with_state_bound(sys, guards)
    timepts = as_timepts(timepts)
    x0 = as_initial_state(initial_state, sys)
    law = concurrent_law(sys)
    if law is not None and engine != "python":
        raise ValueError(f"engine: the law {law!r} records a concurrent-"
                         f"learning stack between segments, which only the "
                         f"'python' engine runs (engine={engine!r})")
    if engine == "python":
        ivp = {"rtol": rtol, "atol": atol}
        if max_step is not None:
            ivp["max_step"] = as_positive_scalar(max_step, "max_step")
        if law is not None:
            params = dict(params or {})
            history = params.pop("cl_stack", None)
            if history is not None and not isinstance(history, HistoryStack):
                raise TypeError(f"params: 'cl_stack' is the stack to "
                                f"continue from, a HistoryStack (the "
                                f"history of an earlier response), got "
                                f"{type(history).__name__}")
            return concurrent_response(
                sys, timepts, inputs, x0, law=law, params=params,
                history=history, solve_ivp_method=method,
                solve_ivp_kwargs=ivp, gain_bound=guards.gain_bound,
                bounds=guards.bounds, max_steps=guards.max_steps,
                max_wall_time=guards.max_wall_time,
                on_divergence=guards.on_divergence)
        return guarded_response(
            sys, timepts, inputs, x0, params=params,
            gain_bound=guards.gain_bound, bounds=guards.bounds,
            max_steps=guards.max_steps, max_wall_time=guards.max_wall_time,
            on_divergence=guards.on_divergence, solve_ivp_method=method,
            solve_ivp_kwargs=ivp)
    if as_budget(guards.max_wall_time, "max_wall_time",
                 DEFAULT_MAX_WALL_TIME) is not None:
        raise ValueError(f"guards: max_wall_time is a guard of the 'python' "
                         f"engine only (engine={engine!r})")
    from ..engine.response import input_output_response

    return input_output_response(
        sys, timepts, inputs, x0, params, method=method, rtol=rtol,
        atol=atol, max_step=max_step, gain_bound=guards.gain_bound,
        max_steps=guards.max_steps, on_divergence=guards.on_divergence,
        engine=engine, bounds=guards.bounds)
