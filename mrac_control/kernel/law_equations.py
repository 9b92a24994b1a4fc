"""The equations of the adaptive law, written once.

`adaptive_law` builds its block from these functions and the fast paths
compile the same functions (see `mrac_control.kernel`). With the stacked
gains and regressor

.. math::

    \\Theta = [K_1 \\;\\; K_2 \\;\\; W^T] \\in \\mathbb{R}^{m \\times N},
    \\qquad \\bar\\phi = \\begin{bmatrix} x \\\\ -r \\\\ \\phi(x)
    \\end{bmatrix} \\in \\mathbb{R}^N, \\qquad N = n + p + q,

the law is :math:`u = -\\Theta \\bar\\phi = -K_1 x + K_2 r - W^T \\phi`
and its gains move as

.. math::

    \\dot\\Theta = a \\cdot \\mathcal{M}(\\Theta, s \\bar\\phi^T \\Gamma),
    \\qquad s = S e, \\quad e = x - x_m,

where S is :math:`(B^T B)^{-1} B^T P` (the paper's form) or
:math:`B^T P` (the textbook form), :math:`\\Gamma =
\\operatorname{blkdiag}(\\Gamma_x, \\Gamma_r, \\Gamma_w)`, a the
adaptation switch (1 without one) and :math:`\\mathcal{M}` a robust
modification (`mrac_control.blocks.modifications`; the identity for the
paper's law).

Parameter vector theta (`pack_law`): a header ``[n, m, p, q, feature,
modification, mod_1, mod_2, adapt_input, n_centers]``, then S (m x n),
Gamma (N x N), then the feature's numbers (RBF: the inverse of
:math:`2 w^2`, the bias flag, the centres row-major), then a scratch
area of n + m + 2N numbers that the kernel overwrites (e, s, phibar,
phibar^T Gamma): it spares an allocation per call in compiled code. A
parameter vector therefore serves one evaluation at a time (each run
of a batch has its own).
"""

import math

import numpy as np

from .jit import jitable

__all__ = ["FEATURE_CODES", "MODIFICATION_CODES", "HEADER", "pack_law",
           "law_update", "law_output", "feature_values", "theta_rate",
           "law_sizes", "gain_index"]

#: Feature kinds of the law, by code.
FEATURE_CODES = {"none": 0, "bias": 1, "states": 2, "rbf": 3, "external": 4}
#: Modification codes, by `Modification.name`.
MODIFICATION_CODES = {"none": 0, "sigma": 1, "e": 2, "projection": 3,
                      "deadzone": 4}
#: Length of the header of theta.
HEADER = 10


def pack_law(S, gamma, n, m, p, q, feature=0, modification=(0, 0.0, 0.0),
             adapt_input=False, centers=None, inv_two_width2=0.0,
             rbf_bias=False):
    """Return the parameter vector theta of the law's kernel.

    Parameters
    ----------
    S : ndarray, (m, n)
        Error gain of the law, s = S e.
    gamma : ndarray, (N, N)
        Block-diagonal learning rate, N = n + p + q.
    n, m, p, q : int
        Sizes of x, u, r and of the features phi.
    feature : int, optional
        A value of `FEATURE_CODES`.
    modification : (int, float, float), optional
        Code of `MODIFICATION_CODES` and its two parameters.
    adapt_input : bool, optional
        Whether the law reads an adaptation switch (its last input).
    centers : ndarray, (nc, n), optional
        RBF centres.
    inv_two_width2 : float, optional
        :math:`1 / (2 w^2)` of the RBF.
    rbf_bias : bool, optional
        Whether the RBF features end with a constant 1.

    Returns
    -------
    ndarray
    """
    centers = np.zeros((0, n)) if centers is None else np.asarray(centers)
    header = [n, m, p, q, feature, modification[0], modification[1],
              modification[2], float(bool(adapt_input)), centers.shape[0]]
    N = n + p + q
    return np.concatenate([np.asarray(header, dtype=float), np.ravel(S),
                           np.ravel(gamma), [inv_two_width2, float(rbf_bias)],
                           np.ravel(centers),
                           np.zeros(n + m + 2 * N)]).astype(float)


@jitable(inline=True)
def _work(theta, n, m, N):
    """The scratch area at the end of theta (see the module docstring)."""
    return theta[theta.size - (n + m + 2 * N):]


@jitable(inline=True)
def law_sizes(theta):
    """Return (n, m, p, q) from theta."""
    return int(theta[0]), int(theta[1]), int(theta[2]), int(theta[3])


@jitable
def feature_values(x, u, theta, phi):
    """Write the features phi(x) (q entries) of the law into `phi`."""
    n, m, p, q = law_sizes(theta)
    kind = int(theta[4])
    if kind == 1:
        phi[0] = 1.0
    elif kind == 2:
        for i in range(n):
            phi[i] = x[i]
    elif kind == 3:
        N = n + p + q
        at = HEADER + m * n + N * N
        scale = theta[at]
        nc = int(theta[9])
        c0 = at + 2
        for k in range(nc):
            d2 = 0.0
            for i in range(n):
                d = x[i] - theta[c0 + k * n + i]
                d2 += d * d
            phi[k] = math.exp(-d2 * scale)
        if theta[at + 1] != 0.0:
            phi[nc] = 1.0
    elif kind == 4:
        for k in range(q):
            phi[k] = u[2 * n + p + k]


@jitable(inline=True)
def gain_index(j, c, n, m, p):
    """Return the state index of Theta[j, c] (K1, K2, W row-major)."""
    if c < n:
        return j * n + c
    if c < n + p:
        return m * n + j * p + (c - n)
    return m * (n + p) + (c - n - p) * m + j


@jitable(inline=True)
def theta_rate(code, p1, p2, gains, s, g, e, gamma, g0, n, m, p, out):
    """Write the modified derivative of the stacked gains into `out`.

    `gains` and `out` hold Theta (m x N) in the law's state layout
    (`gain_index`; with n = N and p = 0 that is Theta row-major); `s` is
    the error signal (m), `g` the product phibar^T Gamma (N), `e` the
    tracking error (n') and ``gamma[g0:g0 + N * N]`` the learning rate
    (N x N, row-major). `code` is a value of
    `MODIFICATION_CODES` with parameters `p1`, `p2` (sigma; bound and
    epsilon of the projection; dead-zone width). See
    `mrac_control.blocks.modifications` for the laws.
    """
    N = g.size
    for j in range(m):
        for c in range(N):
            out[gain_index(j, c, n, m, p)] = s[j] * g[c]
    if code == 1 or code == 2:
        leak = p1
        if code == 2:
            norm = 0.0
            for j in range(m):
                norm += s[j] * s[j]
            leak = p1 * math.sqrt(norm)
        for j in range(m):
            for c in range(N):
                acc = 0.0
                for k in range(N):
                    acc += gains[gain_index(j, k, n, m, p)] * gamma[
                        g0 + k * N + c]
                out[gain_index(j, c, n, m, p)] -= leak * acc
    elif code == 3:
        bound2 = p1 * p1
        eps = p2
        scale = 2.0 * (1.0 + eps) / (eps * bound2)
        for j in range(m):
            norm2 = 0.0
            push = 0.0
            for c in range(N):
                th = gains[gain_index(j, c, n, m, p)]
                norm2 += th * th
                push += scale * th * out[gain_index(j, c, n, m, p)]
            f = ((1.0 + eps) * norm2 - bound2) / (eps * bound2)
            if f > 0.0 and push > 0.0:
                ggrad = np.zeros(N)
                quad = 0.0
                for c in range(N):
                    acc = 0.0
                    for k in range(N):
                        acc += gamma[g0 + c * N + k] * scale * gains[
                            gain_index(j, k, n, m, p)]
                    ggrad[c] = acc
                    quad += scale * gains[gain_index(j, c, n, m, p)] * acc
                for c in range(N):
                    out[gain_index(j, c, n, m, p)] -= f * push / quad * ggrad[c]
    elif code == 4:
        size = 0.0
        for i in range(e.size):
            size += e[i] * e[i]
        size = math.sqrt(size)
        mu = 0.0 if size <= p1 else 1.0 - p1 / size
        for k in range(out.size):
            out[k] *= mu


@jitable(inline=True)
def _regressor(u, theta, phibar):
    """Write phibar = [x, -r, phi] from the law's inputs."""
    n, m, p, q = law_sizes(theta)
    for i in range(n):
        phibar[i] = u[i]
    for k in range(p):
        phibar[n + k] = -u[2 * n + k]
    if q:
        feature_values(u, u, theta, phibar[n + p:])


@jitable
def law_update(t, x, u, theta, dx):
    """Write the gains' derivative (layout K1, K2, W row-major).

    `x` holds the gains; `u` the law's inputs ``[x, xm, r, phi?,
    adapt?]``.
    """
    n, m, p, q = law_sizes(theta)
    N = n + p + q
    work = _work(theta, n, m, N)
    e = work[:n]
    s = work[n:n + m]
    phibar = work[n + m:n + m + N]
    g = work[n + m + N:]
    for i in range(n):
        e[i] = u[i] - u[n + i]
    for j in range(m):
        acc = 0.0
        for i in range(n):
            acc += theta[HEADER + j * n + i] * e[i]
        s[j] = acc
    _regressor(u, theta, phibar)
    g0 = HEADER + m * n
    for c in range(N):
        acc = 0.0
        for k in range(N):
            acc += phibar[k] * theta[g0 + k * N + c]
        g[c] = acc
    theta_rate(int(theta[5]), theta[6], theta[7], x, s, g, e, theta, g0, n, m,
               p, dx)
    if theta[8] != 0.0:
        on = u[2 * n + p + (q if int(theta[4]) == 4 else 0)]
        for k in range(dx.size):
            dx[k] *= on


@jitable
def law_output(t, x, u, theta, y):
    """Write u = -K1 x + K2 r - W^T phi, then W^T phi when q > 0."""
    n, m, p, q = law_sizes(theta)
    N = n + p + q
    phibar = _work(theta, n, m, N)[n + m:n + m + N]
    _regressor(u, theta, phibar)
    for j in range(m):
        acc = 0.0
        ad = 0.0
        for c in range(N):
            term = x[gain_index(j, c, n, m, p)] * phibar[c]
            acc += term
            if c >= n + p:
                ad += term
        y[j] = -acc
        if q:
            y[m + j] = ad
