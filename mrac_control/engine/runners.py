"""Integration of a group of runs, on the engines of the batch.

Every engine integrates every run with a method of
`scipy.integrate.solve_ivp` (default ``'RK45'``, the Dormand-Prince 5(4)
pair): ``'compiled_dopri'`` with the compiled copy of
`mrac_control.engine.dopri` (the right-hand side and the integrator
compiled together; ``'RK45'`` or ``'DOP853'``), ``'compiled'`` and
``'generated'`` with `solve_ivp` itself on the compiled or the Python
right-hand side, so that they agree step for step (the names of
`mrac_control.sim.engines.ENGINES`). A run stops early, flagged,
when a watched state (an adaptive gain) reaches its bound, when a state
stops being finite, or when its budget of accepted steps is spent; the
defaults are those of `twr.simulate` (`mrac_control.sim.guards`).
"""

import numpy as np
from scipy.integrate import solve_ivp

from ..sim._watch import STATUS_REASONS, fastest_state, start_step, stop_error
from .._validation import as_budget, as_positive_scalar
from ..sim.engines import as_engine
from ..sim.guards import DEFAULT_MAX_STEPS, ON_DIVERGENCE, gain_bound_value
from ..blocks.gains import gain_layout
from ..sim.inputs import inputs_at
from .codegen import compiling
from .dopri import METHODS as COMPILED_METHODS

__all__ = ["BATCH_ENGINES", "resolve_engine", "check_method", "integrate_group", "group_outputs",
           "Outcome", "watched_states", "solve_run", "run_error", "input_function",
           "check_options"]

#: The engines of the batch (names of `mrac_control.sim.engines.ENGINES`).
BATCH_ENGINES = ("auto", "compiled_dopri", "compiled", "generated")
#: Where the engines the batch does not run do run.
BATCH_ELSEWHERE = {
    "python": "python-control's engine runs one run at a time in "
              "twr.simulate(engine='python'); the batch's Python engine "
              "is 'generated'",
}
#: Runs per chunk of the compiled integrator's parallel loop.
PARALLEL_CHUNK = 4


def check_options(rtol, atol, max_step, gain_bound, max_steps, on_divergence,
                  engine, door="simulate_batch"):
    """Validate the solver and divergence options; return them."""
    rtol = as_positive_scalar(rtol, "rtol")
    atol = as_positive_scalar(atol, "atol")
    max_step = (np.inf if max_step is None
                else as_positive_scalar(max_step, "max_step"))
    if gain_bound is not None and not (isinstance(gain_bound, str)
                                       and gain_bound == "auto"):
        gain_bound = as_positive_scalar(gain_bound, "gain_bound")
    max_steps = as_budget(max_steps, "max_steps", DEFAULT_MAX_STEPS,
                          integer=True)
    if on_divergence not in ON_DIVERGENCE:
        raise ValueError(f"on_divergence: must be one of {ON_DIVERGENCE}, "
                         f"got {on_divergence!r}")
    as_engine(engine, BATCH_ENGINES, door, hints=BATCH_ELSEWHERE)
    return rtol, atol, max_step, gain_bound, max_steps


def check_method(method, engine):
    """Refuse on ``'compiled_dopri'`` a `method` its integrator lacks.

    It runs the methods of `mrac_control.engine.dopri.METHODS`
    (``'RK45'``, ``'DOP853'``).
    """
    if engine == "compiled_dopri" and not (
            isinstance(method, str) and method in COMPILED_METHODS):
        name = method if isinstance(method, str) else method.__name__
        raise ValueError(f"method: the compiled integrator "
                         f"(engine='compiled_dopri') runs "
                         f"{' or '.join(map(repr, COMPILED_METHODS))}, got "
                         f"{name!r}; engine='compiled' or 'generated' runs "
                         f"any solve_ivp method")
    return method


def resolve_engine(engine, code, method="RK45"):
    """Return the engine that runs a group's `LoopCode` with `method`.

    ``'auto'`` is ``'compiled_dopri'`` when the loop compiles and
    `method` is one of its integrator's (``'RK45'``, ``'DOP853'``),
    ``'compiled'`` when it compiles, else
    ``'generated'``; a compiled engine on a loop that does not compile
    is an `ImportError` (no numba) or a `ValueError`, naming ``engine``.
    """
    as_engine(engine, BATCH_ENGINES, "simulate_batch", hints=BATCH_ELSEWHERE)
    check_method(method, engine)
    if engine == "generated":
        return engine
    if code.jit:
        if engine == "auto":
            return ("compiled_dopri" if isinstance(method, str)
                    and method in COMPILED_METHODS else "compiled")
        return engine
    if engine != "auto":
        from ..kernel.jit import NUMBA
        if not NUMBA:
            raise ImportError(f"engine: {engine!r} needs numba "
                              f"(pip install numba)")
        raise ValueError(f"engine: {engine!r} cannot compile this loop (a "
                         f"block is not a kernel); use engine='auto' or "
                         f"'generated'")
    return "generated"


def watched_states(code, gain_bound, z0, signal_bounds=None):
    """Return the watched signals and each run's bounds on them.

    A state is watched by its index, an output by the number of states
    plus its index.

    Parameters
    ----------
    code : LoopCode
    gain_bound : 'auto', float or None
        Bound on the gains (`mrac_control.gain_layout`); ``'auto'``:
        `mrac_control.sim.guards.default_gain_bound` of each run's
        initial gains, as `twr.simulate`; None: no bound.
    z0 : ndarray, (M, nz)
        Initial states of the runs.
    signal_bounds : dict, optional
        Further bounds by state or output label (they replace a gain's
        bound): one bound for every run, or one per run, (M,) (inf: none).

    Returns
    -------
    index : ndarray of int
    bounds : ndarray, (M, len(index))
    """
    gains = np.flatnonzero(gain_layout(code.loop))
    values = [gain_bound_value(gain_bound, row[gains]) for row in z0]
    labels = code.state_labels + code.output_labels
    limits = np.full((len(z0), len(labels)), np.inf)
    if len(z0) and values[0] is not None:
        limits[:, gains] = np.array(values)[:, None]
    for label, bound in (signal_bounds or {}).items():
        limits[:, labels.index(label)] = bound
    index = np.flatnonzero(np.isfinite(limits).any(axis=0)).astype(np.int64)
    return index, np.ascontiguousarray(limits[:, index])


class Outcome:
    """The result of integrating one group.

    Attributes
    ----------
    states : ndarray, (M, nz, nt)
        NaN after a run's stop time.
    status, which, nfev : ndarray of int, (M,)
    t_stop : ndarray, (M,)
    watch : ndarray of int
        The watched states.
    bounds : ndarray, (M, len(watch))
        Each run's bounds on them.
    max_steps : int or None
        The budget of accepted steps.
    method : str or OdeSolver
        The method that integrated the group.
    """

    def __init__(self, states, status, t_stop, which, nfev, watch=(),
                 bounds=None, max_steps=None, method="RK45"):
        self.method = method
        self.states, self.status = states, status
        self.t_stop, self.which, self.nfev = t_stop, which, nfev
        self.watch, self.bounds = np.asarray(watch, dtype=int), bounds
        self.max_steps = max_steps

    def error(self, k, labels, prefix, t0=None):
        """The `DivergenceError` of run `k` of the group, or None."""
        return run_error(int(self.status[k]), int(self.which[k]),
                         float(self.t_stop[k]), labels, self.states[k],
                         bound=bound_of(int(self.which[k]), self.watch,
                                        self.bounds[k]),
                         max_steps=self.max_steps, prefix=prefix, t0=t0)


def bound_of(which, watch, bounds):
    """The bound of watched state `which`, or None."""
    hit = np.flatnonzero(np.asarray(watch) == which)
    return float(bounds[hit[0]]) if hit.size else None


def group_outputs(group, engine, specialise, states, timepts,
                  method="RK45"):
    """Return the outputs of a group's runs, (M, ny, nt).

    Parameters
    ----------
    group : Group
        The runs (``code``, ``theta``, ``table``; the table's columns are
        the inputs at `timepts`, or its first ones).
    engine : {'compiled_dopri', 'compiled', 'generated'}
        The engine that runs the group (`resolve_engine`).
    specialise : bool
        Whether the compiled module is specialised on the runs.
    states : ndarray, (M, nz, nt)
        The runs' states at `timepts`.
    timepts : ndarray, (nt,)
    method : str, optional
        The method of the group's integration: on ``'compiled_dopri'``
        the outputs come from the same compiled module.
    """
    code = group.code
    M, nt = states.shape[0], timepts.size
    table = np.ascontiguousarray(group.table[:, :, :nt])
    out = np.empty((M, len(code.output_labels), nt))
    if engine == "compiled_dopri":
        module = code.module(True, group.theta if specialise else None,
                             method)
        with compiling(module, "outputs_runs", code.loop.name):
            module.outputs_runs(np.ascontiguousarray(states), group.theta,
                                table, timepts, out)
        return out
    module = code.module(engine == "compiled")
    sig = np.zeros(module.NSIG)
    for i in range(M):
        for k in range(nt):
            module.out_fn(timepts[k], states[i, :, k], table[i, :, k],
                          group.theta[i], out[i, :, k], sig)
    return out


def integrate_group(group, timepts, *, rtol, atol, max_step, gain_bound,
                    max_steps, engine, parallel=True, specialise=False,
                    signal_bounds=None, method="RK45"):
    """Integrate the runs of a `Group`; return an `Outcome`.

    `method` is the `solve_ivp` method of the group; on
    ``'compiled_dopri'``, one of `mrac_control.engine.dopri.METHODS`.

    With `specialise` the compiled module is specialised on the runs'
    structure (`LoopCode.module`): faster per run, one more compile per
    structure (cached on disk). `signal_bounds` are further bounds by
    state or output label, as in `watched_states`.
    """
    code = group.code
    M, nz = group.z0.shape
    watch, bounds = watched_states(code, gain_bound, group.z0, signal_bounds)
    states = np.empty((M, nz, timepts.size))
    status = np.zeros(M, dtype=np.int64)
    which = np.full(M, -1, dtype=np.int64)
    nfev = np.zeros(M, dtype=np.int64)
    t_stop = np.zeros(M)
    budget = np.iinfo(np.int64).max if max_steps is None else int(max_steps)
    bounds = np.ascontiguousarray(bounds)
    if engine == "compiled_dopri":
        module = code.module(True, group.theta if specialise else None,
                             method)
        args = (group.z0, group.theta, group.table, timepts, rtol, atol,
                max_step, watch, bounds, budget, states, status, t_stop,
                which, nfev)
        # One chunk runs on one thread anyway: the serial loop saves the
        # threaded loop's compile (about a quarter of a structure's).
        parallel = parallel and M > PARALLEL_CHUNK
        entry = "integrate_parallel" if parallel else "integrate_serial"
        with compiling(module, entry, code.loop.name):
            if parallel:
                from numba import set_parallel_chunksize
                # Chunks of a few runs go to whichever thread is free, so
                # a core busy with other work does not hold up the batch.
                previous = set_parallel_chunksize(PARALLEL_CHUNK)
                try:
                    module.integrate_parallel(*args)
                finally:
                    set_parallel_chunksize(previous)
            else:
                module.integrate_serial(*args)
        return Outcome(states, status, t_stop, which, nfev, watch, bounds,
                       max_steps, method)
    module = code.module(engine == "compiled")
    with compiling(module, "rhs", code.loop.name):
        for i in range(M):
            result = solve_run(module, group.z0[i], group.theta[i],
                               group.table[i], timepts, rtol, atol,
                               max_step, watch, bounds[i], budget,
                               method)
            states[i], status[i], t_stop[i], which[i], nfev[i] = result
    return Outcome(states, status, t_stop, which, nfev, watch, bounds,
                   max_steps, method)


def input_function(timepts, table):
    """Return u(t), linear between the columns of `table` (as python-control)."""
    def uin(t):
        out = np.empty(table.shape[0])
        inputs_at(t, timepts, table, out)
        return out
    return uin


class _Budget:
    """The budget and finiteness event of `solve_run`.

    It counts accepted steps as `guarded_response`'s event does: after
    the step that exceeds the budget at :math:`t_b` its value is
    :math:`t_b - t`, so the solver stops there.
    """

    terminal = True

    def __init__(self, z0, budget):
        self.budget = budget
        self.steps, self.stop_at = 0, None
        self.last_t, self.last_z = -np.inf, np.array(z0, dtype=float)
        self.bad = -1

    def __call__(self, t, z):
        if not np.all(np.isfinite(z)):
            self.bad = int(np.flatnonzero(~np.isfinite(z))[0])
            return -1.0
        if t > self.last_t:
            if self.last_t > -np.inf:
                self.steps += 1
            self.last_t, self.last_z = t, np.array(z)
            if self.stop_at is None and self.steps > self.budget:
                self.stop_at = t
        return 1.0 if self.stop_at is None else self.stop_at - t


def solve_run(module, z0, theta, table, timepts, rtol, atol, max_step,
              watch, bounds, budget=None, method="RK45"):
    """Integrate one run with `solve_ivp` on a generated rhs.

    Returns (states with NaN after a stop, status, stop time, signal
    index, nfev), with the status codes of
    `mrac_control.sim.guards.STATUS_REASONS`; the index is the watched
    signal that reached its bound (an output as the number of states
    plus its index, see `watched_states`), the fastest state when the
    budget of accepted steps ran out, the non-finite state, or -1.
    """
    uin = input_function(timepts, table)
    sig = np.zeros(module.NSIG)

    def fun(t, z):
        dz = np.zeros(z.size)
        module.rhs(t, z, uin(t), theta, dz, sig)
        return dz

    n = z0.size
    y_out = np.zeros(module.NOUT)
    reads_outputs = bool(np.any(watch >= n))

    def watched(t, z):
        if not reads_outputs:
            return np.abs(z[watch])
        module.out_fn(t, z, uin(t), theta, y_out, sig)
        return np.abs(np.concatenate([z, y_out])[watch])

    events = []
    if len(watch):
        def margin(t, z):      # one event for all bounds: one call a step
            values = watched(t, z)
            return float(np.min(bounds - values)) if np.all(
                np.isfinite(values)) else -1.0
        margin.terminal = True
        events.append(margin)
    stop = _Budget(z0, np.inf if budget is None else budget)
    events.append(stop)
    out = np.full((z0.size, timepts.size), np.nan)
    sol = solve_ivp(fun, (timepts[0], timepts[-1]), z0, method=method,
                    t_eval=timepts, rtol=rtol, atol=atol,
                    max_step=max_step, events=events,
                    **start_step(lambda: fun(timepts[0], z0), timepts[0],
                                 timepts[-1]))
    y = np.asarray(sol.y, dtype=float).reshape(z0.size, -1)
    out[:, :y.shape[1]] = y
    out[:, 0] = z0               # t_eval starts at t0, as the compiled
                                 # engine records it even when it fails
    times = np.asarray(sol.t, dtype=float)
    status, which, t_stop = 0, -1, float(times[-1]) if times.size else 0.0
    hit = [k for k, times in enumerate(sol.t_events or []) if times.size]
    if hit:
        k = hit[0]
        t_stop = float(sol.t_events[k][0])
        if events[k] is not stop:     # the watched signal nearest its bound
            values = watched(t_stop, sol.y_events[k][0])
            status, which = 2, int(watch[int(np.argmax(values - bounds))])
        elif stop.stop_at is not None:
            status, t_stop = 3, stop.stop_at
            which = fastest_state(stop.last_z, fun(t_stop, stop.last_z))
        else:
            status, which = 4, stop.bad
    elif not sol.success:
        status, t_stop = 1, stop.last_t
    return out, status, t_stop, which, sol.nfev


def run_error(status, which, t_stop, labels, states, *, bound=None,
              max_steps=None, response=None, prefix="simulation", t0=None):
    """Return the `DivergenceError` of a generated run, or None.

    Parameters
    ----------
    status, which, t_stop
        As `solve_run` and the compiled integrator return them.
    labels : list of str
        The loop's state labels, then its output labels.
    states : ndarray, (nz, nt)
        The run's states (NaN after its stop).
    bound : float, optional
        The gain bound (status 2).
    max_steps : int, optional
        The budget (status 3).
    response, prefix
        As `mrac_control.sim._watch.stop_error`.
    t0 : float, optional
        The start time (for the mean step of a spent budget).

    Returns
    -------
    DivergenceError or None
    """
    if status == 0:
        return None
    reason = STATUS_REASONS[int(status)]
    value = np.nan
    if reason == "solver":       # the largest state at the last output
        done = np.flatnonzero(np.isfinite(states).all(axis=0))
        last = (states[:, done[-1]] if done.size
                else np.zeros(states.shape[0]))
        which = int(np.argmax(np.abs(last)))
        value = float(last[which])
    signal = labels[which] if which >= 0 else "state"
    detail = None
    if reason == "solver":
        detail = "a step size below the spacing of floats"
    elif reason == "steps" and t0 is not None:
        # the budget is spent on the step after the last one allowed
        detail = f"mean step {(t_stop - t0) / (max_steps + 1):.3g}"
    return stop_error(reason, time=t_stop, signal=signal, value=value,
                      bound=bound if reason == "bound" else None,
                      response=response, prefix=prefix,
                      budget=f"{max_steps} solver steps", detail=detail,
                      cause="is the largest state" if reason == "solver"
                      else None)
