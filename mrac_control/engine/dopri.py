"""Template of the compiled integrator: scipy's explicit Runge-Kutta pairs.

`source` returns the integrator's source for a method, a template
copied into every generated loop module (`mrac_control.engine.codegen`)
after the loop's ``rhs`` and ``out_fn``, so that numba compiles the
integrator with that right-hand side built in and caches the result on
disk. It follows `scipy.integrate.solve_ivp` step for step with the
method's name (`METHODS`): ``'RK45'``, the Dormand-Prince 5(4) pair
(tableau from `scipy.integrate.RK45`, quartic dense output), or
``'DOP853'``, the 8(5,3) pair of `mrac_control.engine.dop853`; the same
initial step, error norm, step-size controller and dense output, with
the loop's inputs interpolated linearly between the output times as
`control.input_output_response` does.

The template is two parts. The step around the method (`DRIVER`: the
initial step, the controller, the stages from the method's tableau, the
output times, the watched bounds, the budget and the entry points) is
shared; the method's part defines its tableau, ``_NS`` (stages per step),
``_NK`` (rows of the stage array), ``_NQ`` (rows of the dense output's
coefficients), ``_EXPONENT`` and the functions ``_error_norm``,
``_dense_coefficients`` (which returns the evaluations it takes) and
``_dense``. A generated module holds only the method it runs.

The template's free names ``np``, ``njit``, ``prange``, ``rhs``,
``out_fn``, ``NSIG`` and ``NOUT`` are those of the generated module,
which defines them before it. The methods' constants are module names
(this module's for RK45, ``_A``, ``_B``, ``_C``, ``_E``, ``_P``,
``_EXPONENT``, and the controller's ``_SAFETY``, ``_MIN_FACTOR``,
``_MAX_FACTOR``), which the template imports (numba freezes them into
the compiled code) and another copy of the algorithm (the benchmarks'
lockstep integrator) reads from here.

Status of a run (`mrac_control.sim.guards.STATUS_REASONS`): 0 success,
1 the solver stopped (a step size below the spacing of floats: a
non-finite or exploding state), 2 a watched signal reached its bound
(at the time the step's dense output reaches it, located by bisection
as `solve_ivp` locates a terminal event), 3
the budget of accepted steps is spent (the watched index is then the
state that changes fastest, as `guarded_response` names it).
"""

import numpy as np
from scipy.integrate import RK45 as _RK45

from . import dop853 as _dop853

__all__ = ["SOURCE", "DRIVER", "METHODS", "source"]

#: Dormand-Prince 5(4): scipy's tableau and the step-size controller.
_A = np.ascontiguousarray(_RK45.A)
_B = np.ascontiguousarray(_RK45.B)
_E = np.ascontiguousarray(_RK45.E)
_P = np.ascontiguousarray(_RK45.P)
_EXPONENT = -1.0 / (_RK45.error_estimator_order + 1)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
#: The nodes.
_C = _RK45.C.copy()
_NS = _RK45.n_stages
_NK = _NS + 1
_NQ = _P.shape[1]

#: Dormand-Prince 5(4)'s part of the template (see above).
RK45_SOURCE = '''\
from mrac_control.engine.dopri import (_NS, _NK, _NQ, _A, _B, _C, _E, _P,
                                       _EXPONENT)

@njit(cache=True, nogil=True, error_model="numpy")
def _error_norm(K, h, y, y_new, atol, rtol):
    # RK45._estimate_error_norm: the RMS of the embedded 4th-order error
    n = y.size
    norm = 0.0
    for i in range(n):
        acc = 0.0
        for j in range(_NS + 1):
            acc += K[j, i] * _E[j]
        sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        norm += (acc * h / sc) ** 2
    return np.sqrt(norm / n)


@njit(cache=True, nogil=True, error_model="numpy")
def _dense_coefficients(t, h, y, y_new, K, Q, ytmp, t_eval, table, theta,
                        uin, sig):
    # RK45._dense_output_impl: Q = K' P, no further evaluation
    for i in range(y.size):
        for c in range(_NQ):
            acc = 0.0
            for s in range(_NS + 1):
                acc += K[s, i] * _P[s, c]
            Q[c, i] = acc
    return 0


@njit(cache=True, nogil=True, error_model="numpy")
def _dense(t, h, y, Q, x, out):
    # The quartic dense output of the step from (t, y) at t + x h.
    p1 = x
    p2 = p1 * x
    p3 = p2 * x
    p4 = p3 * x
    for i in range(y.size):
        out[i] = (h * (Q[0, i] * p1 + Q[1, i] * p2 + Q[2, i] * p3
                       + Q[3, i] * p4) + y[i])
'''

#: The methods of the compiled integrator: name -> the method's part.
METHODS = {"RK45": RK45_SOURCE, "DOP853": _dop853.SOURCE}


def source(method="RK45"):
    """Return the integrator's template for `method` (a key of `METHODS`)."""
    if method not in METHODS:
        raise ValueError(f"method: the compiled integrator runs one of "
                         f"{list(METHODS)}, got {method!r}")
    return METHODS[method] + "\n\n" + DRIVER


#: The step around the method, shared by every method (see above).
DRIVER = '''\
from mrac_control.sim.inputs import inputs_at
from mrac_control.engine.dopri import _SAFETY, _MIN_FACTOR, _MAX_FACTOR

@njit(cache=True, nogil=True, error_model="numpy")
def _derivative(t, y, times, table, theta, uin, sig, dz):
    inputs_at(t, times, table, uin)
    rhs(t, y, uin, theta, dz, sig)


@njit(cache=True, nogil=True, error_model="numpy")
def _rms_scaled(a, y, atol, rtol):
    acc = 0.0
    for i in range(a.size):
        sc = atol + abs(y[i]) * rtol
        acc += (a[i] / sc) ** 2
    return np.sqrt(acc / a.size)


@njit(cache=True, nogil=True, error_model="numpy")
def _fastest(y, f):
    # mrac_control.sim._watch.fastest_state, for the budget report
    best, k = -1.0, 0
    for i in range(y.size):
        rate = abs(f[i]) / (1.0 + abs(y[i]))
        if not rate <= best:
            best, k = rate, i
    return k


@njit(cache=True, nogil=True, error_model="numpy")
def _excess(t, y, watch, bounds, t_eval, table, theta, uin, sig, y_out):
    # The watched signal furthest past its bound at (t, y), and by how
    # much (NaN counts as past it); -1 when every one is inside.
    n = y.size
    have_outputs = False
    worst, excess = -1, 0.0
    for w in range(watch.size):
        index = watch[w]
        if index < n:
            value = y[index]
        else:                   # an output, n + its index
            if not have_outputs:
                inputs_at(t, t_eval, table, uin)
                out_fn(t, y, uin, theta, y_out, sig)
                have_outputs = True
            value = y_out[index - n]
        if not abs(value) < bounds[w]:
            over = abs(value) - bounds[w]
            if not over == over:
                over = np.inf
            if worst < 0 or over > excess:
                worst, excess = index, over
    return worst


@njit(cache=True, nogil=True, error_model="numpy")
def _crossing(t, h, y, Q, watch, bounds, t_eval, table, theta, uin, sig,
              y_out, ytmp):
    # Bisect the step's dense output for the first time a watched signal
    # reaches its bound (the end of the step is past it), as the
    # terminal event of solve_ivp locates it; return (time, index).
    lo, hi = 0.0, 1.0
    _dense(t, h, y, Q, hi, ytmp)
    index = _excess(t + h, ytmp, watch, bounds, t_eval, table, theta, uin,
                    sig, y_out)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:
            break
        _dense(t, h, y, Q, mid, ytmp)
        found = _excess(t + mid * h, ytmp, watch, bounds, t_eval, table,
                        theta, uin, sig, y_out)
        if found >= 0:
            hi, index = mid, found
        else:
            lo = mid
    return t + hi * h, index


@njit(cache=True, nogil=True, error_model="numpy")
def _initial_step(t0, tf, y, f, max_step, atol, rtol, f1, ytmp, t_eval,
                  table, theta, uin, sig):
    # scipy.integrate._ivp.common.select_initial_step (one evaluation)
    d0 = _rms_scaled(y, y, atol, rtol)
    d1 = _rms_scaled(f, y, atol, rtol)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, tf - t0)
    for i in range(y.size):
        ytmp[i] = y[i] + h0 * f[i]
    _derivative(t0 + h0, ytmp, t_eval, table, theta, uin, sig, f1)
    for i in range(y.size):
        f1[i] -= f[i]
    d2 = _rms_scaled(f1, y, atol, rtol) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (-_EXPONENT)
    h_abs = min(100 * h0, tf - t0, max_step)
    if h1 < h_abs:                           # not when h1 is NaN (scipy)
        h_abs = h1
    return h_abs


@njit(cache=True, nogil=True, error_model="numpy")
def _stages(t, h, t_new, y, K, y_new, ytmp, t_eval, table, theta, uin, sig):
    # scipy's rk_step from K[0] = f(t, y): the stages, the new state and
    # K[_NS], the derivative there
    n = y.size
    for s in range(1, _NS):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * _A[s, j]
            ytmp[i] = y[i] + acc * h
        _derivative(t + _C[s] * h, ytmp, t_eval, table, theta, uin, sig,
                    K[s])
    for i in range(n):
        acc = 0.0
        for j in range(_NS):
            acc += K[j, i] * _B[j]
        y_new[i] = y[i] + h * acc
    _derivative(t_new, y_new, t_eval, table, theta, uin, sig, K[_NS])


@njit(cache=True, nogil=True, error_model="numpy")
def _step(t, tf, h_abs, max_step, y, f, K, y_new, ytmp, rtol, atol, t_eval,
          table, theta, uin, sig):
    # One accepted step (scipy's RungeKutta._step_impl); returns (t_new,
    # h, the next step's size, evaluations), t_new NaN when the step
    # size fell below the spacing of floats
    min_step = 10 * abs(np.nextafter(t, np.inf) - t)
    if h_abs > max_step:
        h_abs = max_step
    elif h_abs < min_step:
        h_abs = min_step
    rejected = False
    nfev = 0
    while True:
        if not h_abs >= min_step:        # also NaN
            return np.nan, 0.0, h_abs, nfev
        t_new = t + h_abs
        if t_new > tf:
            t_new = tf
        h = t_new - t
        h_abs = abs(h)
        for i in range(y.size):
            K[0, i] = f[i]
        _stages(t, h, t_new, y, K, y_new, ytmp, t_eval, table, theta, uin,
                sig)
        nfev += _NS
        norm = _error_norm(K, h, y, y_new, atol, rtol)
        if norm < 1:
            if norm == 0:
                factor = _MAX_FACTOR
            else:
                factor = min(_MAX_FACTOR, _SAFETY * norm ** _EXPONENT)
            if rejected:
                factor = min(1.0, factor)
            return t_new, h, h_abs * factor, nfev
        shrink = _SAFETY * norm ** _EXPONENT
        if not shrink > _MIN_FACTOR:     # also when norm is NaN
            shrink = _MIN_FACTOR
        h_abs *= shrink
        rejected = True


@njit(cache=True, nogil=True, error_model="numpy")
def integrate_run(z0, theta, table, t_eval, rtol, atol, max_step, watch,
                  bounds, max_steps, out):
    """Integrate one run; return (status, t_stop, signal index, nfev).

    `watch` holds the bounded signals: a state by its index, an output
    by n + its index. `max_steps` bounds the accepted steps, as
    `guarded_response`'s: the run stops after the step that exceeds it.
    """
    n = z0.size
    nt = t_eval.size
    K = np.empty((_NK, n))
    Q = np.empty((_NQ, n))
    y = z0.copy()
    y_new = np.empty(n)
    ytmp = np.empty(n)
    f = np.empty(n)
    y_out = np.empty(max(NOUT, 1))
    uin = np.empty(max(table.shape[0], 1))
    # zeros, not empty: a block's early stage may read (and multiply by
    # zero) inputs that are set later in the same evaluation
    sig = np.zeros(NSIG)
    for i in range(n):
        for k in range(nt):
            out[i, k] = np.nan
    t0 = t_eval[0]
    tf = t_eval[nt - 1]
    _derivative(t0, y, t_eval, table, theta, uin, sig, f)
    h_abs = _initial_step(t0, tf, y, f, max_step, atol, rtol, K[1], ytmp,
                          t_eval, table, theta, uin, sig)
    nfev = 2
    steps = 0
    t = t0
    k = 0
    while k < nt and t_eval[k] <= t0:
        for i in range(n):
            out[i, k] = y[i]
        k += 1
    # solve_ivp interpolates the points at t0 in the first step: its
    # dense output, and so its evaluations, are counted as scipy's
    pending = k > 0
    while t < tf:
        t_new, h, h_abs, spent = _step(t, tf, h_abs, max_step, y, f, K,
                                       y_new, ytmp, rtol, atol, t_eval,
                                       table, theta, uin, sig)
        nfev += spent
        if not t_new == t_new:
            return 1, t, -1, nfev
        have_q = False
        first = k
        if pending or (k < nt and t_eval[k] <= t_new):
            nfev += _dense_coefficients(t, h, y, y_new, K, Q, ytmp, t_eval,
                                        table, theta, uin, sig)
            have_q = True
            pending = False
            while k < nt and t_eval[k] <= t_new:
                _dense(t, h, y, Q, (t_eval[k] - t) / h, ytmp)
                for i in range(n):
                    out[i, k] = ytmp[i]
                k += 1
        if watch.size and _excess(t_new, y_new, watch, bounds, t_eval, table,
                                  theta, uin, sig, y_out) >= 0:
            if not have_q:
                nfev += _dense_coefficients(t, h, y, y_new, K, Q, ytmp,
                                            t_eval, table, theta, uin, sig)
            t_cross, index = _crossing(t, h, y, Q, watch, bounds, t_eval,
                                       table, theta, uin, sig, y_out, ytmp)
            for j in range(first, k):       # recorded past the crossing
                if t_eval[j] > t_cross:
                    for i in range(n):
                        out[i, j] = np.nan
            return 2, t_cross, index, nfev
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            f[i] = K[_NS, i]
        steps += 1
        if steps > max_steps:
            return 3, t, _fastest(y, f), nfev
    return 0, t, -1, nfev


@njit(cache=True, nogil=True, error_model="numpy")
def _run_one(i, z0, theta, table, t_eval, rtol, atol, max_step, watch,
             bounds, max_steps, out, status, t_stop, which, nfev):
    # Private copies: views of the batch arrays would share their
    # reference counts with the other threads (every slice updates it).
    result = np.empty(out.shape[1:])
    status[i], t_stop[i], which[i], nfev[i] = integrate_run(
        z0[i].copy(), theta[i].copy(), table[i].copy(), t_eval.copy(), rtol,
        atol, max_step, watch.copy(), bounds[i].copy(), max_steps, result)
    out[i] = result


@njit(parallel=True, cache=True, error_model="numpy")
def integrate_parallel(z0, theta, table, t_eval, rtol, atol, max_step, watch,
                       bounds, max_steps, out, status, t_stop, which, nfev):
    """Integrate every run in numba's threads (``prange``)."""
    for i in prange(z0.shape[0]):
        _run_one(i, z0, theta, table, t_eval, rtol, atol, max_step, watch,
                 bounds, max_steps, out, status, t_stop, which, nfev)


@njit(cache=True, nogil=True, error_model="numpy")
def integrate_serial(z0, theta, table, t_eval, rtol, atol, max_step, watch,
                     bounds, max_steps, out, status, t_stop, which, nfev):
    """Integrate every run in the calling thread (for executors)."""
    for i in range(z0.shape[0]):
        _run_one(i, z0, theta, table, t_eval, rtol, atol, max_step, watch,
                 bounds, max_steps, out, status, t_stop, which, nfev)


@njit(cache=True, nogil=True, error_model="numpy")
def outputs_runs(states, theta, table, t_eval, out):
    """Write the loop outputs of every run and output time into `out`."""
    nt = t_eval.size
    nz = states.shape[1]
    z = np.empty(nz)
    y = np.empty(NOUT)
    uin = np.empty(max(table.shape[1], 1))
    sig = np.zeros(NSIG)
    for i in range(states.shape[0]):
        for k in range(nt):
            for j in range(nz):
                z[j] = states[i, j, k]
            for j in range(table.shape[1]):
                uin[j] = table[i, j, k]
            out_fn(t_eval[k], z, uin, theta[i], y, sig)
            for j in range(NOUT):
                out[i, j, k] = y[j]
'''

#: The Dormand-Prince 5(4) integrator, as the text of a module.
SOURCE = source("RK45")
