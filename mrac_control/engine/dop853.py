"""The 8(5,3) pair of the compiled integrator: scipy's ``DOP853``.

`SOURCE` is the method's part of the integrator's template
(`mrac_control.engine.dopri`, which holds the step around it): the
tableau of `scipy.integrate.DOP853` (read from
`scipy.integrate._ivp.dop853_coefficients`, not retyped), its error
norm, which combines the 5th- and 3rd-order estimates, and its 7th-order
dense output, which takes three more stages. With the driver's initial
step and step-size controller (exponent -1/8: the error estimator is of
order 7) it is ``solve_ivp(method='DOP853')`` step for step.
"""

import numpy as np
from scipy.integrate import DOP853 as _DOP853
from scipy.integrate._ivp import dop853_coefficients as _coefficients

__all__ = ["SOURCE"]

#: Stages of a step; K[_NS] is the derivative at the step's end.
_NS = _DOP853.n_stages
#: Rows of the stage array: the step's, its end, the dense output's three.
_NK = _coefficients.N_STAGES_EXTENDED
#: Rows of the dense output's coefficients.
_NQ = _coefficients.INTERPOLATOR_POWER
_A = np.ascontiguousarray(_DOP853.A)
_B = np.ascontiguousarray(_DOP853.B)
_C = np.ascontiguousarray(_DOP853.C)
_E3 = np.ascontiguousarray(_DOP853.E3)
_E5 = np.ascontiguousarray(_DOP853.E5)
_D = np.ascontiguousarray(_DOP853.D)
#: The dense output's stages: rows _NS + 1 ... of the full tableau.
_A_EXTRA = np.ascontiguousarray(_DOP853.A_EXTRA)
_C_EXTRA = np.ascontiguousarray(_DOP853.C_EXTRA)
_EXPONENT = -1.0 / (_DOP853.error_estimator_order + 1)

#: The method's part of the template (`mrac_control.engine.dopri`).
SOURCE = '''\
from mrac_control.engine.dop853 import (_NS, _NK, _NQ, _A, _B, _C, _E3, _E5,
                                        _D, _A_EXTRA, _C_EXTRA, _EXPONENT)

@njit(cache=True, nogil=True, error_model="numpy")
def _error_norm(K, h, y, y_new, atol, rtol):
    # DOP853._estimate_error_norm: the 5th-order estimate, damped by
    # the 3rd-order one where that is much smaller
    err5 = 0.0
    err3 = 0.0
    n = y.size
    for i in range(n):
        sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        a5 = 0.0
        a3 = 0.0
        for j in range(_NS + 1):
            a5 += K[j, i] * _E5[j]
            a3 += K[j, i] * _E3[j]
        err5 += (a5 / sc) ** 2
        err3 += (a3 / sc) ** 2
    if err5 == 0 and err3 == 0:
        return 0.0
    return abs(h) * err5 / np.sqrt((err5 + 0.01 * err3) * n)


@njit(cache=True, nogil=True, error_model="numpy")
def _dense_coefficients(t, h, y, y_new, K, Q, ytmp, t_eval, table, theta,
                        uin, sig):
    # DOP853._dense_output_impl: three more stages, then the seven rows
    # of the interpolant; returns the evaluations it took
    n = y.size
    for e in range(_A_EXTRA.shape[0]):
        s = _NS + 1 + e
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * _A_EXTRA[e, j]
            ytmp[i] = y[i] + acc * h
        _derivative(t + _C_EXTRA[e] * h, ytmp, t_eval, table, theta, uin,
                    sig, K[s])
    for i in range(n):
        delta = y_new[i] - y[i]
        Q[0, i] = delta
        Q[1, i] = h * K[0, i] - delta
        Q[2, i] = 2 * delta - h * (K[_NS, i] + K[0, i])
        for r in range(_D.shape[0]):
            acc = 0.0
            for j in range(_NK):
                acc += _D[r, j] * K[j, i]
            Q[3 + r, i] = h * acc
    return _A_EXTRA.shape[0]


@njit(cache=True, nogil=True, error_model="numpy")
def _dense(t, h, y, Q, x, out):
    # Dop853DenseOutput at t + x h: the rows from the last, times x and
    # 1 - x in turn
    for i in range(y.size):
        acc = 0.0
        for r in range(_NQ - 1, -1, -1):
            acc += Q[r, i]
            if (_NQ - 1 - r) % 2 == 0:
                acc *= x
            else:
                acc *= 1 - x
        out[i] = acc + y[i]
'''
