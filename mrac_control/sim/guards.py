"""Simulations that report divergence instead of hiding it.

An adaptive loop that loses stability does not fail politely: its gains
drift, then burst, and the ODE solver either grinds to a halt in ever
smaller steps or returns non-finite numbers. `guarded_response` wraps
`control.input_output_response` so that such a run stops at once with a
`DivergenceError` (or a flagged, truncated result) that says *when* and
*which signal*:

- a state or output leaves its bound (``gain_bound`` for every adaptive
  gain a law declares, see `mrac_control.gain_layout`; ``bounds`` for
  named signals): detected by a
  terminal `scipy.integrate.solve_ivp` event, so the reported time is
  the crossing time, located by the solver's root finder;
- a state becomes non-finite, or the solver fails (it cannot take a
  step, typically because the state is exploding): the reported time is
  that of the last accepted step and the signal the state whose
  derivative is non-finite there, else the largest state;
- the run exhausts its budget of solver steps (or of wall-clock time):
  the loop is stiff for the solver, typically a learning rate so high
  that the gains move on a time scale far below the plant's. The signal
  is the state that changes fastest there.

Safe defaults, on unless switched off (each a module constant; the
batch paths of `mrac_control.twr.batch` import and apply the same ones):

- ``gain_bound='auto'``: every adaptive gain stays below
  `default_gain_bound` of the initial gains,
  ``DEFAULT_GAIN_BOUND_FACTOR * max(DEFAULT_GAIN_BOUND_FLOOR, max|K(0)|)``
  (100 for the paper's initial gains, whose largest entry is 1);
- ``max_steps='auto'``: at most `DEFAULT_MAX_STEPS` solver steps;
- ``max_wall_time='auto'``: `DEFAULT_MAX_WALL_TIME` (None: no limit).

Pass a number to change a default, None to switch it off.
"""

import time

import control as ct
import numpy as np

from ._watch import (STATUS_REASONS, DivergenceError, Watch, divergence,
                     start_step)
from .inputs import as_initial_state, as_inputs, as_timepts, input_function
from .results import SimulationResponse
from ..blocks.gains import gain_layout
from .._validation import (as_budget, as_positive_scalar, check_keywords,
                          keywords_of)

__all__ = ["DivergenceError", "guarded_response", "ON_DIVERGENCE",
           "DEFAULT_GAIN_BOUND_FACTOR", "DEFAULT_GAIN_BOUND_FLOOR",
           "DEFAULT_MAX_STEPS", "DEFAULT_MAX_WALL_TIME", "default_gain_bound",
           "gain_bound_value", "STATUS_REASONS"]

#: Accepted values of ``on_divergence``.
ON_DIVERGENCE = ("raise", "flag")

#: Default gain bound relative to the initial gains: a gain whose
#: magnitude reaches this many times the largest initial gain is taken
#: as diverged. The paper's runs stay below 7 times (the circle 4 m
#: off: 6.9), a run wound up by saturated wheels passes 1,000 times.
DEFAULT_GAIN_BOUND_FACTOR = 100.0
#: Smallest reference magnitude of the gains for `default_gain_bound`, so
#: that gains starting at zero still get a bound (of 100).
DEFAULT_GAIN_BOUND_FLOOR = 1.0
#: Default budget of accepted solver steps of one run. The paper's 30 s
#: take 175 RK45 steps, 600 s with measurement noise 2,853; a learning
#: rate of 1e6 on the robot takes about 650 steps per simulated second
#: (about 1 ms of wall time each), so the budget stops such a stiff run
#: after about ten seconds instead of letting it grind on.
DEFAULT_MAX_STEPS = 10_000
#: Default wall-clock budget of one run (s); None: no limit (the result
#: would depend on the machine's speed).
DEFAULT_MAX_WALL_TIME = None

def default_gain_bound(initial_gains, factor=DEFAULT_GAIN_BOUND_FACTOR,
                       floor=DEFAULT_GAIN_BOUND_FLOOR):
    """Return the default bound on the adaptive gains of a run.

    .. math::

        \\bar K = f \\max\\big(k_0, \\max_{ij} |K_{ij}(0)|\\big)

    with the factor f (`DEFAULT_GAIN_BOUND_FACTOR`) and the floor
    :math:`k_0` (`DEFAULT_GAIN_BOUND_FLOOR`).

    Parameters
    ----------
    initial_gains : array_like
        The initial gains (any shape; may be empty).
    factor : float, optional
        f > 0.
    floor : float, optional
        :math:`k_0` > 0.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If an initial gain is not finite, or `factor` or `floor` is not
        > 0.
    """
    factor = as_positive_scalar(factor, "factor")
    floor = as_positive_scalar(floor, "floor")
    gains = np.ravel(np.asarray(initial_gains, dtype=float))
    if not np.all(np.isfinite(gains)):
        raise ValueError("initial_gains: has non-finite entries (NaN or inf)")
    largest = float(np.abs(gains).max()) if gains.size else 0.0
    return factor * max(floor, largest)


def gain_bound_value(gain_bound, initial_gains):
    """Return the bound of a run's gains, or None for no bound.

    Parameters
    ----------
    gain_bound : 'auto', float or None
        As the ``gain_bound`` of `guarded_response`.
    initial_gains : ndarray
        The run's initial gains (the states `gain_layout` flags).

    Returns
    -------
    float or None

    Raises
    ------
    ValueError
        If `gain_bound` is a number but the system has no gains, or is
        not a positive number or ``'auto'``.
    """
    if isinstance(gain_bound, str):
        if gain_bound != "auto":
            raise ValueError(f"gain_bound: expected 'auto', a number > 0 or "
                             f"None, got {gain_bound!r}")
        return default_gain_bound(initial_gains) if initial_gains.size \
            else None
    if gain_bound is None:
        return None
    gain_bound = as_positive_scalar(gain_bound, "gain_bound")
    if not initial_gains.size:
        raise ValueError("gain_bound: the system has no adaptive gains (no "
                         "block declares any, see mrac_control.gain_layout)")
    return gain_bound


def checked_bounds(bounds, states, outputs):
    """Check `bounds` (signal label -> bound > 0) against a system's labels.

    Returns the bounds as floats (an empty dict for None); raises
    `TypeError`/`ValueError` naming ``bounds`` or the entry.
    """
    if bounds is None:
        return {}
    if not isinstance(bounds, dict):
        raise TypeError(f"bounds: expected a dict of signal label to "
                        f"bound, got {type(bounds).__name__}")
    checked = {}
    for label, limit in bounds.items():
        if label not in states and label not in outputs:
            raise ValueError(f"bounds: no state or output named {label!r}; "
                             f"states are {states}, outputs {outputs}")
        checked[label] = as_positive_scalar(limit, f"bounds[{label!r}]")
    return checked


def start_outside_error(label, value, limit, bounds):
    """The `ValueError` of a run that starts outside a bound."""
    source = (f"bounds[{label!r}]" if isinstance(bounds, dict)
              and label in bounds else "gain_bound")
    return ValueError(f"{source}: initial_state has {label} = {value:.4g}, "
                      f"already outside the bound {limit:.4g}")


def _watch_list(sys, states, outputs, gain_bound, bounds, x0):
    """Return the watched state and output indices and their limits.

    A tuple (state index, state limits, output index, output limits).
    """
    limits = {}, {}
    gains = [int(k) for k in np.flatnonzero(gain_layout(sys))]
    gain_bound = gain_bound_value(gain_bound, x0[gains])
    if gain_bound is not None:
        limits[0].update({k: gain_bound for k in gains})
    for label, limit in checked_bounds(bounds, states, outputs).items():
        if label in states:
            limits[0][states.index(label)] = limit
        else:
            limits[1][outputs.index(label)] = limit
    out = []
    for kind in (0, 1):
        index = np.array(sorted(limits[kind]), dtype=int)
        out += [index, np.array([limits[kind][k] for k in index], dtype=float)]
    return tuple(out)


#: Keywords of `control.input_output_response` that `guarded_response`
#: passes on (the others it sets itself).
_IORESP_KEYWORDS = keywords_of(
    ct.input_output_response,
    exclude=("sysdata", "sys", "timepts", "inputs", "initial_state",
             "ignore_errors", "solve_ivp_kwargs")) + [
                 "solve_ivp_method", "t_eval", "return_x"]


def _stopped_at_start(sys, t0, x0, u0, params):
    """The response of a run whose derivative at t0 is not finite.

    `solve_ivp` would loop for ever on its first step (`start_step`);
    the run is its start alone, failed, for the guards to report.
    """
    y0 = np.asarray(sys.output(t0, x0, u0, params), dtype=float)
    return ct.TimeResponseData(
        np.array([t0]), y0.reshape(-1, 1),
        np.asarray(x0, dtype=float).reshape(-1, 1),
        np.asarray(u0, dtype=float).reshape(-1, 1), issiso=sys.issiso(),
        output_labels=sys.output_labels, state_labels=sys.state_labels,
        input_labels=sys.input_labels, sysname=sys.name, success=False,
        message="the derivative at the start is not finite")


def guarded_response(sys, timepts, inputs=0.0, initial_state=0.0, *,
                     gain_bound="auto", bounds=None, on_divergence="raise",
                     max_steps="auto", max_wall_time="auto",
                     solve_ivp_kwargs=None, **kwargs):
    """Simulate like `input_output_response`, reporting divergence.

    The simulation stops at the first time :math:`t^*` with

    .. math::

        |z_k(t^*)| \\ge \\bar z_k \\ \\text{for a bounded state or output } z_k,
        \\quad \\text{or} \\quad x(t^*) \\notin \\mathbb{R}^N,
        \\quad \\text{or a solver failure or an exhausted budget,}

    and raises `DivergenceError` (``on_divergence='raise'``) or returns
    the response up to :math:`t^*` flagged (``'flag'``).

    Parameters
    ----------
    sys : control.NonlinearIOSystem
        The system, e.g. an MRAC loop.
    timepts : array_like
        Strictly increasing output times.
    inputs, initial_state : float or array_like, optional
        As ``U`` and ``X0`` of `control.input_output_response`. Note
        that the initial state of an MRAC loop holds its initial gains:
        see `mrac_control.mrac_response`, which fills them in.
    gain_bound : 'auto', float or None, optional
        Bound > 0 on the magnitude of every adaptive gain (the states
        `mrac_control.gain_layout` flags: each law declares its own).
        Default ``'auto'``: `default_gain_bound` of the initial gains
        (no bound when the system has no gain states); None: unbounded.
    bounds : dict, optional
        Further bounds by state or output label, e.g. ``{'y': 1e3}``
        (outputs are evaluated at every accepted solver step).
    on_divergence : {'raise', 'flag'}, optional
        Raise `DivergenceError` (default), or return the truncated
        response, whose ``diverged`` is True and ``divergence`` the
        (unraised) error.
    max_steps : 'auto', int or None, optional
        Largest number of accepted solver steps; default ``'auto'``:
        `DEFAULT_MAX_STEPS`; None: no limit. A run that needs more is
        stiff for the solver and stops with ``reason='steps'``.
    max_wall_time : 'auto', float or None, optional
        Largest wall-clock time (s) of the run; default ``'auto'``:
        `DEFAULT_MAX_WALL_TIME` (None, no limit).
    solve_ivp_kwargs : dict, optional
        Passed on to `scipy.integrate.solve_ivp`; its ``events`` are kept
        and ours appended.
    **kwargs
        Passed on to `control.input_output_response` (``params``,
        ``solve_ivp_method``, ...); ``ignore_errors`` is ours to set.

    Returns
    -------
    SimulationResponse
        The response of `control.input_output_response`, with
        ``diverged`` (bool), ``divergence`` (`DivergenceError` or None),
        ``steps`` (accepted solver steps) and ``engine='python'``.

    Raises
    ------
    DivergenceError
        On divergence when ``on_divergence='raise'``.
    ValueError
        If `timepts` is not strictly increasing, `inputs` has the wrong
        shape, a bound or budget is not > 0 or names no state,
        `on_divergence` is unknown, or the initial state is not finite
        or already outside a bound.
    TypeError
        For an unknown keyword (the message lists the close matches).
    """
    if on_divergence not in ON_DIVERGENCE:
        raise ValueError(f"on_divergence: must be one of {ON_DIVERGENCE}, "
                         f"got {on_divergence!r}")
    if not isinstance(sys, ct.NonlinearIOSystem):
        raise TypeError(f"sys: expected a control.NonlinearIOSystem, got "
                        f"{type(sys).__name__}")
    if "ignore_errors" in kwargs:
        raise TypeError("ignore_errors: not accepted; use on_divergence")
    check_keywords(kwargs, _IORESP_KEYWORDS, "guarded_response")
    max_steps = as_budget(max_steps, "max_steps", DEFAULT_MAX_STEPS,
                          integer=True)
    max_wall_time = as_budget(max_wall_time, "max_wall_time",
                              DEFAULT_MAX_WALL_TIME)
    timepts = as_timepts(timepts)
    labels = list(sys.state_labels)
    outputs = list(sys.output_labels)
    x0 = as_initial_state(initial_state, sys)
    sidx, slim, oidx, olim = _watch_list(sys, labels, outputs, gain_bound,
                                         bounds, x0)
    names = [labels[k] for k in sidx] + [outputs[k] for k in oidx]
    table = as_inputs(inputs, sys.ninputs, timepts)
    u_at = input_function(timepts, table)
    watch = Watch(sys, labels, names, sidx, oidx,
                   np.concatenate([slim, olim]), u_at, kwargs.get("params"),
                   float(timepts[0]), x0, max_steps, max_wall_time)
    if watch.limits.size:
        start = watch.values(float(timepts[0]), x0)
        over = ~(np.abs(start) < watch.limits)
        if np.any(over):
            k = int(np.flatnonzero(over)[0])
            raise start_outside_error(names[k], start[k], watch.limits[k],
                                      bounds)
    ivp = dict(solve_ivp_kwargs or {})
    user_events = ivp.get("events")
    if user_events is None:
        ivp["events"] = [watch]
    elif callable(user_events):
        ivp["events"] = [user_events, watch]
    else:
        ivp["events"] = [*user_events, watch]
    t0, params = float(timepts[0]), kwargs.get("params")
    watch.clock = time.perf_counter()
    if start_step(lambda: sys.dynamics(t0, x0, u_at(t0), params), t0,
                  timepts[-1]):
        raw = _stopped_at_start(sys, t0, x0, u_at(t0), params)
    else:
        raw = ct.input_output_response(
            sys, timepts, inputs, x0, solve_ivp_kwargs=ivp,
            ignore_errors=True, **kwargs)
    response = SimulationResponse.from_response(
        raw, engine="python", divergence=divergence(watch, raw, timepts),
        steps=watch.steps)
    error = response.divergence
    if error is not None and on_divergence == "raise":
        raise error
    return response
