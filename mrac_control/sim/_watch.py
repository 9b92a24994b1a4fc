"""The event and the error reports of `guarded_response`.

Internal: `mrac_control.sim.guards` is the public face (it re-exports
`DivergenceError`).
"""

import time

import numpy as np

__all__ = ["DivergenceError", "Watch", "divergence", "STATUS_REASONS",
           "stop_error", "fastest_state", "start_step"]

#: Why a run of a generated engine stopped, by its status code (0: it
#: reached the horizon). The python-control engine reports the same
#: reasons, so the same run gives the same `DivergenceError` on each.
STATUS_REASONS = {1: "solver", 2: "bound", 3: "steps", 4: "nonfinite"}

_ADVICE = ("Lower the learning rates, use an implicit solver "
           "(solve_ivp_method='LSODA' or 'Radau'), or raise max_steps "
           "/ max_wall_time (None: no budget)")


class DivergenceError(RuntimeError):
    """A simulation diverged: a state left its bound or is not finite.

    A subclass of `RuntimeError` (what `control.input_output_response`
    raises when the solver fails), so existing handlers still catch it.
    The parameters are kept as attributes of the same names.

    Parameters
    ----------
    message : str
        The error message.
    time : float
        Time of the divergence (the bound crossing, or the last accepted
        solver step).
    signal : str
        Label of the state (or output) that diverged.
    value : float
        Its value at `time` (may be inf or nan).
    bound : float or None
        The bound it crossed; None for non-finite states or solver
        failure.
    response : control.TimeResponseData or None
        The response up to the divergence (output times before `time`).
    reason : str
        ``'bound'`` (a signal reached its bound), ``'nonfinite'``,
        ``'solver'`` (the solver stopped), ``'steps'`` or ``'wall_time'``
        (a budget ran out: the loop is stiff), or ``'windup'``
        (saturation windup, see `mrac_control.twr.simulate`).
    """

    __module__ = "mrac_control"

    def __init__(self, message, *, time, signal, value=np.nan, bound=None,
                 response=None, reason="bound"):
        super().__init__(message)
        self.time = float(time)
        self.signal = signal
        self.value = float(value)
        self.bound = bound
        self.response = response
        self.reason = reason

    def __reduce__(self):
        # copy, deepcopy and pickle rebuild the error from its attributes
        # (the keyword-only parameters are not in ``args``)
        return _rebuilt_error, (type(self), self.args), self.__dict__


def _rebuilt_error(cls, args):
    """A `DivergenceError` of `args`, its attributes restored after."""
    error = RuntimeError.__new__(cls, *args)
    error.args = args
    return error


def fastest_state(x, dx):
    """Index of the state that changes fastest, relative to its size.

    The rate :math:`|\\dot x_k| / (1 + |x_k|)`, a non-finite derivative
    counting as infinitely fast: the state a budget-spending (stiff)
    run names.
    """
    x, dx = np.asarray(x, dtype=float), np.asarray(dx, dtype=float)
    rate = np.where(np.isfinite(dx), np.abs(dx), np.inf) / (1.0 + np.abs(x))
    return int(np.argmax(rate))


def stop_error(reason, *, time, signal, value=np.nan, bound=None,
               response=None, budget=None, rate=None, detail=None,
               cause=None, prefix="simulation"):
    """Return the `DivergenceError` of a run that stopped early.

    The one place a stop is worded, for every engine.

    Parameters
    ----------
    reason : str
        ``'bound'``, ``'nonfinite'``, ``'solver'``, ``'steps'`` or
        ``'wall_time'`` (see `DivergenceError`).
    time, signal, value, bound, response
        As the attributes of `DivergenceError`.
    budget : str, optional
        The budget spent, e.g. ``'10000 solver steps'`` (``'steps'``,
        ``'wall_time'``).
    rate : float, optional
        d/dt of `signal` where a budget ran out.
    detail : str, optional
        The solver's message (``'solver'``) or the mean step (budgets).
    cause : str, optional
        Why `signal` is named (``'solver'``), e.g. ``'has a non-finite
        derivative'``.
    prefix : str, optional
        What stopped, e.g. ``'run 3'``. Default ``'simulation'``.

    Returns
    -------
    DivergenceError
    """
    t = f"t = {float(time):.6g}"
    if reason == "bound":
        shown = f" = {value:.6g}" if np.isfinite(value) else ""
        message = (f"{prefix} diverged at {t}: {signal}{shown} reached its "
                   f"bound {bound:.6g}")
    elif reason == "nonfinite":
        message = f"{prefix} diverged at {t}: {signal} is not finite"
    elif reason == "solver":
        message = (f"{prefix} diverged at {t}: the solver stopped"
                   + (f" ({detail})" if detail else "")
                   + f"; {signal} = {value:.6g}"
                   + (f" {cause}" if cause else ""))
    elif reason in ("steps", "wall_time"):
        message = (f"{prefix} stopped at {t}: its budget of {budget} ran out"
                   + (f" ({detail})" if detail else "")
                   + f"; the loop is stiff, {signal} changes fastest"
                   + (f" (d/dt = {rate:.3g})" if rate is not None else "")
                   + f". {_ADVICE}")
    else:
        raise ValueError(f"reason: unknown stop reason {reason!r}")
    return DivergenceError(message, time=time, signal=signal, value=value,
                           bound=bound, response=response, reason=reason)


class Watch:
    """The terminal `solve_ivp` event of `guarded_response`.

    Its value is the smallest margin of the watched signals to their
    bounds; it turns non-positive when a signal reaches its bound, a
    state is not finite or a budget runs out. A budget that runs out at
    the accepted time :math:`t_b` gives :math:`t_b - t`, continuous in
    t, so that the solver's root finder locates it at :math:`t_b`.
    """

    terminal = True

    def __init__(self, sys, labels, names, sidx, oidx, limits, u_at, params,
                 t0, x0, max_steps, max_wall_time):
        self.sys, self.labels, self.names = sys, labels, names
        self.sidx, self.oidx, self.limits = sidx, oidx, limits
        self.u_at, self.params = u_at, params
        self.max_steps, self.max_wall_time = max_steps, max_wall_time
        self.found = {}     # first crossing: t, signal, value, bound, reason
        self.last_t, self.last_x = t0, np.array(x0, dtype=float)
        self.steps, self.stop_at = 0, None
        self.clock = time.perf_counter()

    def values(self, t, x):
        values = x[self.sidx]
        if self.oidx.size:
            y = np.asarray(self.sys.output(t, x, self.u_at(t), self.params),
                           dtype=float)
            values = np.concatenate([values, y[self.oidx]])
        return values

    def record(self, t, signal, value, bound, reason):
        if "t" not in self.found or t < self.found["t"]:
            self.found.update(t=t, signal=signal, value=value, bound=bound,
                              reason=reason)

    def _budget(self, t):
        if self.stop_at is None:
            reason = None
            if self.max_steps is not None and self.steps > self.max_steps:
                reason = "steps"
            elif (self.max_wall_time is not None and time.perf_counter()
                  - self.clock > self.max_wall_time):
                reason = "wall_time"
            if reason is None:
                return 1.0
            self.stop_at = t
            self.record(t, None, np.nan, None, reason)
        return self.stop_at - t

    def __call__(self, t, x):
        if not np.all(np.isfinite(x)):
            k = int(np.flatnonzero(~np.isfinite(x))[0])
            self.record(t, self.labels[k], x[k], None, "nonfinite")
            return -1.0
        if t > self.last_t:
            self.steps += 1
            self.last_t, self.last_x = t, np.array(x)
        budget = self._budget(t)
        if not self.limits.size:
            return float(budget)
        values = self.values(t, x)
        margin = self.limits - np.abs(values)
        j = int(np.argmin(margin))
        if not margin[j] > 0:
            self.record(t, self.names[j], values[j], float(self.limits[j]),
                        "bound")
            return -1.0 if np.isnan(margin[j]) else float(margin[j])
        return float(min(margin[j], budget))


def start_step(derivative, t0, t1):
    """``solve_ivp`` keywords that let a run with a bad start end.

    `solve_ivp` picks its first step from the derivative at t0; where
    that is not finite the step is NaN, and its step loop never ends.
    Given a finite first step it shrinks the step until it gives up
    (its "step size too small" failure), which the guards report as a
    solver stop at t0.

    Parameters
    ----------
    derivative : callable
        ``derivative()`` is the right-hand side at the start.
    t0, t1 : float
        The span of the run.

    Returns
    -------
    dict
        ``{}``, or ``{'first_step': ...}`` when the derivative at t0 is
        not finite.
    """
    try:
        finite = np.all(np.isfinite(np.asarray(derivative(), dtype=float)))
    except (ArithmeticError, ValueError):
        finite = False
    if finite:
        return {}
    return {"first_step": max(1e-3 * abs(float(t1) - float(t0)), 1e-300)}


def _derivative(watch, t, x):
    try:
        return np.asarray(watch.sys.dynamics(t, x, watch.u_at(t),
                                             watch.params), dtype=float)
    except (ArithmeticError, ValueError):
        return np.full(x.shape, np.nan)


def _budget_error(watch, response, t0):
    """The error of a run whose step or wall-clock budget ran out."""
    t, x = watch.found["t"], watch.last_x
    dx = _derivative(watch, t, x)
    k = fastest_state(x, dx)
    mean_step = (t - t0) / max(watch.steps, 1)
    spent = (f"{watch.max_steps} solver steps" if watch.found["reason"] ==
             "steps" else f"{watch.max_wall_time:g} s of wall-clock time")
    return stop_error(watch.found["reason"], time=t, signal=watch.labels[k],
                      value=x[k], response=response, budget=spent,
                      rate=dx[k], detail=f"mean step {mean_step:.3g}")


def _solver_error(watch, response, timepts):
    """The error of a run whose solver stopped."""
    t, x = watch.last_t, watch.last_x
    # probe the derivative at the last accepted state, up to one output
    # interval later: the failing steps were taken there
    span = float(np.median(np.diff(timepts)))
    bad = np.zeros(0, dtype=int)
    for probe in t + np.concatenate([[0.0], np.geomspace(1e-9, 1.0, 12)
                                     * span]):
        bad = np.flatnonzero(~np.isfinite(_derivative(watch, probe, x)))
        if bad.size:
            break
    k = int(bad[0]) if bad.size else int(np.argmax(np.abs(x)))
    return stop_error("solver", time=t, signal=watch.labels[k], value=x[k],
                      response=response, detail=response.message,
                      cause="has a non-finite derivative" if bad.size
                      else "is the largest state")


def divergence(watch, response, timepts):
    """Return the DivergenceError of a finished run, or None."""
    found = watch.found
    if found and found["reason"] in ("steps", "wall_time"):
        return _budget_error(watch, response, float(timepts[0]))
    if found:
        reason = ("nonfinite" if found["bound"] is None
                  or not np.isfinite(found["value"]) else found["reason"])
        return stop_error(reason, time=found["t"], signal=found["signal"],
                          value=found["value"], bound=found["bound"],
                          response=response)
    if not response.success:
        return _solver_error(watch, response, timepts)
    return None
