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

Parameter vector theta: `LAW_LAYOUT` (sizes, codes, S, Gamma, the
feature's numbers and a scratch area the kernel overwrites, which spares
an allocation per call in compiled code; a parameter vector therefore
serves one evaluation at a time, and each run of a batch has its own).
"""

import math

import numpy as np

from .jit import jitable
from .layout import Layout, array, code, flag, matrix, real, scratch, size, \
    vector

__all__ = ["FEATURE_CODES", "MODIFICATION_CODES", "LAW_LAYOUT",
           "law_update", "law_output", "feature_values", "theta_rate",
           "law_sizes", "gain_index", "adapt_index", "ADAPT_INPUT_CODES",
           "hold_outward"]

#: Feature kinds of the law, by code.
FEATURE_CODES = {"none": 0, "bias": 1, "states": 2, "rbf": 3, "external": 4}
#: Modification codes, by `Modification.name`.
MODIFICATION_CODES = {"none": 0, "sigma": 1, "e": 2, "projection": 3,
                      "deadzone": 4}
#: What the law's adaptation inputs are: none; one switch ``adapt``
#: scaling every gain rate; per output j a signed clip ``clip[j]`` that
#: holds the gains of u_j against moving it further out.
ADAPT_INPUT_CODES = {"none": 0, "switch": 1, "outward": 2}
#: The law's parameter vector: sizes of x, u, r, the features phi and
#: the RBF centres; the feature kind, the modification and its two
#: numbers, the adaptation inputs (last; `ADAPT_INPUT_CODES`); S (m x n),
#: Gamma (N x N, N = n + p + q), the RBF's 1 / (2 w^2), bias flag and
#: centres; the work area (e, s, phibar, phibar^T Gamma).
LAW_LAYOUT = Layout(
    "law", size("n"), size("m"), size("p"), size("q"), size("nc", 0),
    code("feature", FEATURE_CODES, "none"),
    code("modification", MODIFICATION_CODES, "none"),
    real("mod_1", 0.0), real("mod_2", 0.0),
    code("adapt_input", ADAPT_INPUT_CODES, "none"),
    real("inv_two_width2", 0.0), flag("rbf_bias"),
    array("S", "m", "n"), array("gamma", "n + p + q", "n + p + q"),
    array("centers", "nc", "n", default=()),
    scratch("work", "n + m + 2 * (n + p + q)"))
_L = LAW_LAYOUT.slots
_static = LAW_LAYOUT.static


@jitable(inline=True)
def law_sizes(theta):
    """Return (n, m, p, q) from theta."""
    return (_static(theta, _L.n), _static(theta, _L.m),
            _static(theta, _L.p), _static(theta, _L.q))


@jitable(inline=True)
def adapt_index(theta):
    """Return the index of the adaptation inputs among the law's inputs."""
    n, m, p, q = law_sizes(theta)
    return 2 * n + p + (q if _static(theta, _L.feature) == 4 else 0)


@jitable
def feature_values(x, u, theta, phi):
    """Write the features phi(x) (q entries) of the law into `phi`."""
    n, m, p, q = law_sizes(theta)
    kind = _static(theta, _L.feature)
    if kind == 1:
        phi[0] = 1.0
    elif kind == 2:
        for i in range(n):
            phi[i] = x[i]
    elif kind == 3:
        scale = theta[_L.inv_two_width2]
        nc = _static(theta, _L.nc)
        centers = matrix(theta, _L.centers, nc, n)
        for k in range(nc):
            d2 = 0.0
            for i in range(n):
                d = x[i] - centers[k, i]
                d2 += d * d
            phi[k] = math.exp(-d2 * scale)
        if _static(theta, _L.rbf_bias):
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
def hold_outward(s, clip):
    """Scale s_j by ``1 - abs(clip[j])`` where adapting pushes u_j out.

    Row j of the gains moves u_j by :math:`-s_j \\bar\\phi^T \\Gamma
    \\bar\\phi`, against the sign of s_j; `clip` is the signed fraction
    (-1 to 1) by which each u_j is clipped, positive above its limit.
    Rates that bring u_j back inside are kept.
    """
    for j in range(s.size):
        if s[j] * clip[j] < 0.0:
            s[j] *= 1.0 - min(abs(clip[j]), 1.0)


@jitable(inline=True)
def theta_rate(code, p1, p2, gains, s, g, e, gamma, n, m, p, out):
    """Write the modified derivative of the stacked gains into `out`.

    `gains` and `out` hold Theta (m x N) in the law's state layout
    (`gain_index`; with n = N and p = 0 that is Theta row-major); `s` is
    the error signal (m), `g` the product phibar^T Gamma (N), `e` the
    tracking error (n') and `gamma` the learning rate (N x N). `code` is a value of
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
                    acc += gains[gain_index(j, k, n, m, p)] * gamma[k, c]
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
                        acc += gamma[c, k] * scale * gains[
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
    work = vector(theta, _L.work, n + m + 2 * N)
    e = work[:n]
    s = work[n:n + m]
    phibar = work[n + m:n + m + N]
    g = work[n + m + N:]
    for i in range(n):
        e[i] = u[i] - u[n + i]
    S = matrix(theta, _L.S, m, n)
    for j in range(m):
        acc = 0.0
        for i in range(n):
            acc += S[j, i] * e[i]
        s[j] = acc
    adapt = _static(theta, _L.adapt_input)
    at = adapt_index(theta)
    if adapt == 2:
        hold_outward(s, u[at:at + m])
    _regressor(u, theta, phibar)
    gamma = matrix(theta, _L.gamma, N, N)
    for c in range(N):
        acc = 0.0
        for k in range(N):
            acc += phibar[k] * gamma[k, c]
        g[c] = acc
    theta_rate(_static(theta, _L.modification), theta[_L.mod_1],
               theta[_L.mod_2], x, s, g, e, gamma, n, m, p, dx)
    if adapt == 1:
        on = u[at]
        for k in range(dx.size):
            dx[k] *= on


@jitable
def law_output(t, x, u, theta, y):
    """Write u = -K1 x + K2 r - W^T phi, then W^T phi when q > 0."""
    n, m, p, q = law_sizes(theta)
    N = n + p + q
    phibar = vector(theta, _L.work, n + m + 2 * N)[n + m:n + m + N]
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
