"""Indirect MRAC: estimate A and B online, derive the gains from them.

A series-parallel state predictor estimates the plant
:math:`\\dot x = A x + B u` (Ioannou & Sun 1996, Ch. 4, the
series-parallel identifier; Lavretsky & Wise 2013, the state
predictor), with :math:`\\epsilon = x - \\hat x`:

.. math::

    \\dot{\\hat x} &= A_m (\\hat x - x) + \\hat A x + \\hat B u, \\\\
    \\dot{\\hat A} &= \\gamma_A P \\epsilon x^T, \\qquad
    \\dot{\\hat B} = \\operatorname{Proj}(\\gamma_B P \\epsilon u^T),

with P from :math:`A_m^T P + P A_m = -Q`. The control is the
certainty-equivalence solution of the matching equations
:math:`\\hat A - \\hat B K_1 = A_m`, :math:`\\hat B K_2 = B_m` at each
instant (Ioannou & Sun 1996, Ch. 6, indirect MRAC), in the least-squares
sense when m < n:

.. math::

    K_1 = (\\hat B^T \\hat B)^{-1} \\hat B^T (\\hat A - A_m), \\quad
    K_2 = (\\hat B^T \\hat B)^{-1} \\hat B^T B_m, \\quad
    u = -K_1 x + K_2 r.

The estimation error obeys :math:`\\dot\\epsilon = A_m \\epsilon +
\\tilde A x + \\tilde B u` (:math:`\\tilde A = A - \\hat A`), so
:math:`V = \\epsilon^T P \\epsilon + \\operatorname{tr}(\\tilde A^T
\\tilde A)/\\gamma_A + \\operatorname{tr}(\\tilde B^T \\tilde B)/
\\gamma_B` has :math:`\\dot V = -\\epsilon^T Q \\epsilon` while the
projection is inactive.

**Projection.** :math:`\\hat B` is kept in the convex set
:math:`\\lambda_\\min(\\operatorname{sym}(B_0^T \\hat B)) \\ge b_\\min`
(B_0 a nominal input matrix, sym the symmetric part): on it
:math:`B_0^T \\hat B` is nonsingular, so :math:`\\hat B` keeps full
column rank and the gains exist. On the boundary, an update pointing
out of the set loses its component along the constraint's gradient
:math:`-B_0 v v^T` (v the eigenvector of the smallest eigenvalue), the
projection of Ioannou & Sun (1996), Sec. 4.6; it does not increase V
(the true B lies in the set).
"""

import numpy as np

from ..kernel.jit import jitable
from .._validation import (as_matrix, as_positive_scalar,
                          check_full_column_rank, check_hurwitz,
                          check_system_keywords)
from ..kernel.kernel import Kernel, kernel_system
from ..kernel.layout import Layout, array, matrix, real, size
from .refmodel import lyapunov_matrix

__all__ = ["indirect_adaptive_law", "indirect_gains"]

#: The parameter vector of `indirect_adaptive_law`, named as its
#: ``params``.
INDIRECT_LAYOUT = Layout(
    "indirect", size("n"), size("m"), size("p"), real("gamma_A"),
    real("gamma_B"), real("b_min"), array("indirect_Am", "n", "n"),
    array("indirect_Bm", "n", "p"), array("indirect_P", "n", "n"),
    array("indirect_B0", "n", "m"))
_L = INDIRECT_LAYOUT.slots
_static = INDIRECT_LAYOUT.static


@jitable
def _unpack(x, theta):
    n, m = _static(theta, _L.n), _static(theta, _L.m)
    p = _static(theta, _L.p)
    Am = matrix(theta, _L.indirect_Am, n, n).copy()
    Bm = matrix(theta, _L.indirect_Bm, n, p).copy()
    P = matrix(theta, _L.indirect_P, n, n).copy()
    B0 = matrix(theta, _L.indirect_B0, n, m).copy()
    Ah = x[:n * n].copy().reshape((n, n))
    Bh = x[n * n:n * n + n * m].copy().reshape((n, m))
    xh = x[n * n + n * m:n * n + n * m + n].copy()
    return n, m, p, Am, Bm, P, B0, Ah, Bh, xh


@jitable
def indirect_gains(Ah, Bh, Am, Bm):
    """Return K1, K2 solving the matching equations for the estimates."""
    G = Bh.T @ Bh
    K1 = np.linalg.solve(G, Bh.T @ (Ah - Am))
    K2 = np.linalg.solve(G, Bh.T @ Bm)
    return K1, K2


@jitable
def _control(x, r, Ah, Bh, Am, Bm):
    K1, K2 = indirect_gains(Ah, Bh, Am, Bm)
    return -K1 @ x + K2 @ r


@jitable
def _project(Bdot, Bh, B0, b_min):
    """Remove the outward part of Bdot on the boundary of the B set."""
    M = B0.T @ Bh
    S = 0.5 * (M + M.T)
    w, V = np.linalg.eigh(S)
    if w[0] > b_min:
        return Bdot
    v = V[:, 0].copy()
    grad = -(B0 @ np.outer(v, v))          # gradient of b_min - lambda_min
    push = np.sum(Bdot * grad)
    if push <= 0.0:
        return Bdot
    return Bdot - push / np.sum(grad * grad) * grad


@jitable
def indirect_update(t, x, u, theta, dx):
    """Write the derivative of [A_hat, B_hat, xhat] (row-major)."""
    n, m, p, Am, Bm, P, B0, Ah, Bh, xh = _unpack(x, theta)
    xp = u[:n].copy()
    r = u[n:n + p].copy()
    uc = _control(xp, r, Ah, Bh, Am, Bm)
    Pe = P @ (xp - xh)
    Adot = theta[_L.gamma_A] * np.outer(Pe, xp)
    Bdot = _project(theta[_L.gamma_B] * np.outer(Pe, uc), Bh, B0,
                    theta[_L.b_min])
    xhdot = Am @ (xh - xp) + Ah @ xp + Bh @ uc
    k = 0
    for i in range(n):
        for j in range(n):
            dx[k] = Adot[i, j]
            k += 1
    for i in range(n):
        for j in range(m):
            dx[k] = Bdot[i, j]
            k += 1
    for i in range(n):
        dx[k + i] = xhdot[i]


@jitable
def indirect_output(t, x, u, theta, y):
    """Write u = -K1 x + K2 r, then xhat."""
    n, m, p, Am, Bm, P, B0, Ah, Bh, xh = _unpack(x, theta)
    uc = _control(u[:n].copy(), u[n:n + p].copy(), Ah, Bh, Am, Bm)
    for j in range(m):
        y[j] = uc[j]
    for i in range(n):
        y[m + i] = xh[i]


def indirect_adaptive_law(Am, Bm, *, A_0, B_0, Q=None, gamma_A=1.0,
                          gamma_B=1.0, b_min=None, **kwargs):
    """Create an indirect MRAC law (series-parallel predictor).

    See the module docstring for the law:

    .. math::

        \\dot{\\hat x} = A_m(\\hat x - x) + \\hat A x + \\hat B u, \\quad
        \\dot{\\hat A} = \\gamma_A P \\epsilon x^T, \\quad
        \\dot{\\hat B} = \\operatorname{Proj}(\\gamma_B P \\epsilon u^T),
        \\quad u = -\\hat B^+ (\\hat A - A_m) x + \\hat B^+ B_m r

    Parameters
    ----------
    Am : array_like, (n, n)
        Hurwitz reference-model matrix.
    Bm : array_like, (n, p)
        Reference-model input matrix.
    A_0 : array_like, (n, n)
        Initial estimate of A.
    B_0 : array_like, (n, m)
        Initial estimate of B, full column rank; also the nominal
        direction of the projection, which keeps :math:`\\hat B` on B_0's
        side (:math:`\\lambda_\\min(\\operatorname{sym}(B_0^T \\hat B))
        \\ge b_\\min`). B_0 thus states what the law assumes of the
        plant: the sign (direction) of its input gain, as the sign of b
        in direct MRAC. The law cannot check it without the plant: with
        a B_0 of the wrong sign, the true B lies outside the set, and
        :math:`\\hat B` stops on the boundary, never reaching B, the
        gains keep the wrong sign and the loop diverges (a plant with
        b = 2 under B_0 = -1 does). Check it against your plant
        model (:math:`\\lambda_\\min(\\operatorname{sym}(B_0^T B)) >
        b_\\min`).
    Q : array_like, (n, n), optional
        SPD weight of the Lyapunov equation for P. Default identity.
    gamma_A, gamma_B : float, optional
        Positive learning rates of the estimates (default 1).
    b_min : float, optional
        Lower bound > 0 of :math:`\\lambda_\\min(\\operatorname{sym}(B_0^T
        \\hat B))`; default a tenth of its value at B_0.
    **kwargs
        Passed on to `control.nlsys`. Defaults: ``name='indirect'``,
        inputs ``x[i]``, ``r[k]``; outputs ``u[j]``, ``xhat[i]``; states
        ``A_hat[i,j]``, ``B_hat[i,j]``, ``xhat[i]`` (row-major).

    Returns
    -------
    control.NonlinearIOSystem
        The law; parameters ``indirect_Am``, ``indirect_Bm``,
        ``indirect_P``, ``indirect_B0`` (the projection's B_0),
        ``gamma_A``, ``gamma_B``, ``b_min``. Its declared initial state
        (`mrac_control.initial_state`) is ``[A_0, B_0, 0]``.

    Raises
    ------
    ValueError
        If Am is not Hurwitz, shapes disagree, B_0 is rank deficient, a
        rate or b_min is not positive, or B_0 violates b_min.
    """
    check_system_keywords(kwargs, indirect_adaptive_law)
    Am = as_matrix(Am, "Am")
    n = Am.shape[0]
    Am = as_matrix(Am, "Am", (n, n))
    check_hurwitz(Am, "Am")
    Bm = as_matrix(Bm, "Bm", (n, None))
    A_0 = as_matrix(A_0, "A_0", (n, n))
    B_0 = as_matrix(B_0, "B_0", (n, None))
    check_full_column_rank(B_0, "B_0")
    m, p = B_0.shape[1], Bm.shape[1]
    lam0 = float(np.linalg.eigvalsh(B_0.T @ B_0)[0])   # at B_hat = B_0
    b_min = 0.1 * lam0 if b_min is None else as_positive_scalar(b_min, "b_min")
    if b_min >= lam0:
        raise ValueError(f"b_min: must be below lambda_min(B_0'B_0) = "
                         f"{lam0:.4g}, got {b_min}")
    params = {"indirect_Am": Am, "indirect_Bm": Bm, "indirect_B0": B_0,
              "indirect_P": lyapunov_matrix(Am, np.eye(n) if Q is None
                                            else Q),
              "gamma_A": as_positive_scalar(gamma_A, "gamma_A"),
              "gamma_B": as_positive_scalar(gamma_B, "gamma_B"),
              "b_min": b_min}
    kernel = Kernel(indirect_update, indirect_output,
                    INDIRECT_LAYOUT.packing(None))
    kwargs.setdefault("name", "indirect")
    kwargs.setdefault("inputs", [f"x[{i}]" for i in range(n)]
                      + [f"r[{k}]" for k in range(p)])
    kwargs.setdefault("outputs", [f"u[{j}]" for j in range(m)]
                      + [f"xhat[{i}]" for i in range(n)])
    kwargs.setdefault("states", [f"A_hat[{i},{j}]" for i in range(n)
                                 for j in range(n)]
                      + [f"B_hat[{i},{j}]" for i in range(n)
                         for j in range(m)]
                      + [f"xhat[{i}]" for i in range(n)])
    return kernel_system(kernel, params,
                         gains=list(kwargs["states"])[:n * (n + m)],
                         initial_state=np.concatenate([A_0.ravel(),
                                                       B_0.ravel(),
                                                       np.zeros(n)]),
                         **kwargs)
