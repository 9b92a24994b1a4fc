"""Integration of a group of runs: the numba engine and the Python one.

Both integrate every run with the Dormand-Prince 5(4) pair of
`scipy.integrate.solve_ivp` (``method='RK45'``), the numba engine with
the compiled copy of `_dopri`, the Python engine with `solve_ivp`
itself, so that the two agree step for step. A run stops early, flagged,
when a watched state (an adaptive gain) reaches its bound, when a state
stops being finite, or when its budget of step attempts is spent; the
defaults are those of `twr.simulate` (`mrac_control.sim.guards`).
"""

import numpy as np
from scipy.integrate import solve_ivp

from ..sim.guards import default_gain_bound, gain_states
from ..sim.inputs import inputs_at

__all__ = ["ENGINES", "resolve_engine", "integrate_group", "Outcome",
           "STATUS", "watched_states", "solve_run", "input_function"]

#: Integration engines.
ENGINES = ("auto", "numba", "python")
#: Runs per chunk of the numba engine's parallel loop.
PARALLEL_CHUNK = 4
#: Meaning of the status codes of a run.
STATUS = {0: "ok", 1: "not finite", 2: "bound", 3: "step budget"}


def resolve_engine(engine, code):
    """Return 'numba' or 'python' for a group's `LoopCode`."""
    if engine not in ENGINES:
        raise ValueError(f"engine: expected one of {ENGINES}, got {engine!r}")
    if engine == "python":
        return "python"
    if code.jit:
        return "numba"
    if engine == "numba":
        from ..kernel.jit import NUMBA
        if not NUMBA:
            raise ImportError("engine: 'numba' needs numba "
                              "(pip install numba)")
        raise ValueError("engine: 'numba' cannot compile this loop (a block "
                         "is not a kernel); use engine='auto' or 'python'")
    return "python"


def watched_states(code, gain_bound, z0):
    """Return the watched (gain) states and each run's bounds.

    Parameters
    ----------
    code : LoopCode
    gain_bound : 'auto', float or None
        ``'auto'``: `mrac_control.sim.guards.default_gain_bound` of each
        run's initial gains, as `twr.simulate`; None: no bound.
    z0 : ndarray, (M, nz)
        Initial states of the runs.

    Returns
    -------
    index : ndarray of int
    bounds : ndarray, (M, len(index))
    """
    index = np.array(gain_states(code.state_labels), dtype=np.int64)
    if gain_bound is None or index.size == 0:
        if gain_bound is not None and not isinstance(gain_bound, str):
            raise ValueError("gain_bound: the loop has no gain states")
        return np.zeros(0, dtype=np.int64), np.zeros((len(z0), 0))
    if isinstance(gain_bound, str):
        values = [default_gain_bound(row[index]) for row in z0]
    else:
        values = [float(gain_bound)] * len(z0)
    return index, np.repeat(np.array(values)[:, None], index.size, axis=1)


class Outcome:
    """The result of integrating one group.

    Attributes
    ----------
    states : ndarray, (M, nz, nt)
        NaN after a run's stop time.
    status, which, nfev : ndarray of int, (M,)
    t_stop : ndarray, (M,)
    """

    def __init__(self, states, status, t_stop, which, nfev):
        self.states, self.status = states, status
        self.t_stop, self.which, self.nfev = t_stop, which, nfev


def integrate_group(group, timepts, *, rtol, atol, max_step, gain_bound,
                    max_steps, engine, parallel=True):
    """Integrate the runs of a `Group`; return an `Outcome`."""
    code = group.code
    M, nz = group.z0.shape
    watch, bounds = watched_states(code, gain_bound, group.z0)
    states = np.empty((M, nz, timepts.size))
    status = np.zeros(M, dtype=np.int64)
    which = np.full(M, -1, dtype=np.int64)
    nfev = np.zeros(M, dtype=np.int64)
    t_stop = np.zeros(M)
    budget = np.iinfo(np.int64).max if max_steps is None else int(max_steps)
    bounds = np.ascontiguousarray(bounds)
    if engine == "numba":
        module = code.module(True)
        args = (group.z0, group.theta, group.table, timepts, rtol, atol,
                max_step, watch, bounds, budget, states, status, t_stop,
                which, nfev)
        if parallel:
            from numba import set_parallel_chunksize
            # Chunks of a few runs go to whichever thread is free, so a
            # core busy with other work does not hold up the batch.
            previous = set_parallel_chunksize(PARALLEL_CHUNK)
            try:
                module.integrate_parallel(*args)
            finally:
                set_parallel_chunksize(previous)
        else:
            module.integrate_serial(*args)
        return Outcome(states, status, t_stop, which, nfev)
    module = code.module(False)
    for i in range(M):
        result = solve_run(module, group.z0[i], group.theta[i],
                           group.table[i], timepts, rtol, atol, max_step,
                           watch, bounds[i], budget)
        states[i], status[i], t_stop[i], which[i], nfev[i] = result
    return Outcome(states, status, t_stop, which, nfev)


class _Budget(Exception):
    pass


def input_function(timepts, table):
    """Return u(t), linear between the columns of `table` (as python-control)."""
    def uin(t):
        out = np.empty(table.shape[0])
        inputs_at(t, timepts, table, out)
        return out
    return uin


def solve_run(module, z0, theta, table, timepts, rtol, atol, max_step,
              watch, bounds, budget=None, method="RK45"):
    """Integrate one run with `solve_ivp` on a generated rhs.

    Returns (states with NaN after a stop, status, stop time, index of
    the watched state that reached its bound or -1, nfev). `budget`
    bounds the step attempts, counted as in the compiled engine (six
    right-hand-side evaluations each).
    """
    budget = np.inf if budget is None else 6 * budget + 2
    uin = input_function(timepts, table)
    sig = np.zeros(module.NSIG)
    count = [0]

    def fun(t, z):
        count[0] += 1
        if count[0] > budget:
            raise _Budget
        dz = np.zeros(z.size)
        module.rhs(t, z, uin(t), theta, dz, sig)
        return dz

    events = []
    if len(watch):
        def margin(t, z):      # one event for all bounds: one call a step
            values = np.abs(z[watch])
            return float(np.min(bounds - values)) if np.all(
                np.isfinite(values)) else -1.0
        margin.terminal = True
        events.append(margin)

    def finite(t, z):
        return 1.0 if np.all(np.isfinite(z)) else -1.0
    finite.terminal = True
    events.append(finite)
    out = np.full((z0.size, timepts.size), np.nan)
    try:
        sol = solve_ivp(fun, (timepts[0], timepts[-1]), z0, method=method,
                        t_eval=timepts, rtol=rtol, atol=atol,
                        max_step=max_step, events=events)
    except _Budget:
        return out, 3, np.nan, -1, count[0]
    y = np.asarray(sol.y, dtype=float).reshape(z0.size, -1)
    out[:, :y.shape[1]] = y
    times = np.asarray(sol.t, dtype=float)
    status, which, t_stop = 0, -1, float(times[-1]) if times.size else 0.0
    hit = [k for k, times in enumerate(sol.t_events or []) if times.size]
    if hit:
        k = hit[0]
        t_stop = float(sol.t_events[k][0])
        if k == len(events) - 1:
            status, which = 1, -1
        else:               # the watched state nearest its bound
            z_stop = sol.y_events[k][0][watch]
            status, which = 2, int(watch[int(np.argmax(np.abs(z_stop)
                                                        - bounds))])
    elif not sol.success:
        status = 1
    return out, status, t_stop, which, sol.nfev
