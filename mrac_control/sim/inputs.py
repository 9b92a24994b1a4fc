"""One contract at the door: time points, inputs and initial states.

Every simulation path (`mrac_control.simulate` on each engine,
`guarded_response`, the concurrent-learning and sampled modes, the
generated engines' `input_output_response`) reads its arguments through
these functions, so that one bad input gets one message, starting with
the caller's own name for the argument (passed in as `name`).

The inputs between the time points are interpolated linearly, as
`control.input_output_response` does: `input_function` in Python,
`inputs_at` inside the compiled right-hand sides.
"""

import numpy as np

from .._validation import _as_real_array, _check_magnitude, as_vector
from ..kernel.jit import jitable

__all__ = ["as_timepts", "as_inputs", "as_initial_state", "input_function",
           "inputs_at"]


def as_timepts(timepts, name="timepts"):
    """Return `timepts` as a finite, strictly increasing 1D float array.

    Parameters
    ----------
    timepts : array_like
        The output times.
    name : str, optional
        The caller's name of the argument, which the messages start with.

    Raises
    ------
    TypeError, ValueError
        Naming `name`, for non-numbers, another shape, a non-finite
        entry, fewer than two points or points not strictly increasing.
    """
    timepts = as_vector(timepts, name)
    if timepts.size < 2 or np.any(np.diff(timepts) <= 0):
        raise ValueError(f"{name}: must be at least two strictly increasing "
                         f"time points")
    return timepts


def as_inputs(inputs, ninputs, timepts, name="inputs", vector=False):
    """Return the table of the inputs, shape (ninputs, len(timepts)).

    `inputs` is a scalar (every input constant), one row per input and
    one column per time point (a 1D array for a single input), or, with
    ``vector=True``, one constant vector of ``ninputs`` entries.

    Parameters
    ----------
    inputs : float or array_like
        The inputs.
    ninputs : int
        The system's number of inputs.
    timepts : ndarray
        The checked time points (`as_timepts`).
    name : str, optional
        The caller's name of the argument.
    vector : bool, optional
        Whether one constant vector is accepted (a sampled loop's).

    Returns
    -------
    ndarray

    Raises
    ------
    TypeError, ValueError
        Naming `name`, for non-numbers, a non-finite entry or another
        shape.
    """
    table = _as_real_array(inputs, name, "scalar or array")
    if not np.all(np.isfinite(table)):
        raise ValueError(f"{name}: has non-finite entries (NaN or inf)")
    _check_magnitude(table, name)
    npts = len(timepts)
    if table.ndim == 0:
        return np.full((ninputs, npts), float(table))
    if vector and table.ndim == 1 and table.size == ninputs:
        return np.repeat(table[:, None], npts, axis=1)
    if table.ndim == 1 and ninputs == 1:
        table = table.reshape(1, -1)
    if table.shape != (ninputs, npts):
        also = f", {ninputs} entries," if vector else ""
        raise ValueError(f"{name}: expected a scalar{also} or shape "
                         f"({ninputs}, {npts}) (inputs x time points), got "
                         f"shape {np.shape(inputs)}")
    return table


def as_initial_state(initial_state, sys, name="initial_state"):
    """Return a system's initial state as a finite vector of its size.

    A scalar fills every state; None or a dict (block name -> that
    block's initial state) gives every other block its own initial
    state (`mrac_control.initial_state`).

    Parameters
    ----------
    initial_state : None, float, dict or array_like
        The initial state.
    sys : control.InputOutputSystem or SampledSystem
        The system (its ``nstates``, ``state_labels`` and blocks).
    name : str, optional
        The caller's name of the argument.

    Returns
    -------
    ndarray

    Raises
    ------
    TypeError, ValueError
        Naming `name` (or ``name['block']``), for non-numbers, a wrong
        size, a non-finite entry, or a dict for a single block or naming
        no block.
    """
    from ..blocks.gains import stacked_initial_state

    if initial_state is None or isinstance(initial_state, dict) or \
            not hasattr(sys, "nstates"):
        return stacked_initial_state(sys, initial_state, name)
    x0 = _as_real_array(initial_state, name, "vector")
    x0 = np.full(sys.nstates, float(x0)) if x0.ndim == 0 else x0.ravel()
    labels = list(getattr(sys, "state_labels", ()))
    if x0.size == sys.nstates == len(labels) and not np.all(np.isfinite(x0)):
        bad = labels[int(np.flatnonzero(~np.isfinite(x0))[0])]
        raise ValueError(f"{name}: {bad} is not finite")
    return as_vector(x0, name, sys.nstates)


def input_function(timepts, table):
    """Return u(t): the table's rows interpolated linearly at t.

    Held at the first and last column outside `timepts`; t may be a
    scalar (a vector of inputs) or an array (one column per time).
    """
    rows = table.shape[0]
    return lambda t: np.array([np.interp(t, timepts, row) for row in table]
                              ).reshape((rows,) + np.shape(t))


@jitable
def inputs_at(t, times, table, uin):
    """Write the inputs at t into `uin`, linear between the columns.

    The interpolation of `input_function` in the form the compiled
    right-hand sides call; outside the time points it extrapolates the
    first or last segment (the solvers never evaluate there).
    """
    n = times.size
    idx = np.searchsorted(times, t)
    if idx < 1:
        idx = 1
    if idx > n - 1:
        idx = n - 1
    w = (t - times[idx - 1]) / (times[idx] - times[idx - 1])
    for k in range(table.shape[0]):
        uin[k] = table[k, idx - 1] * (1.0 - w) + table[k, idx] * w
