"""Single-hidden-layer neural-network features, both layers adapted.

``adaptive_law(..., features=shl(n_hidden))`` makes the adaptive term a
neural network (Lewis, Yesildirek & Liu 1996),

.. math::

    u_{ad} = W^T \\bar\\sigma(V^T \\bar x), \\qquad
    \\bar x = [1; x], \\quad
    \\bar\\sigma(z) = [1;\\ \\sigma(z_1);\\ \\dots;\\ \\sigma(z_h)], \\quad
    \\sigma(z) = 1 / (1 + e^{-z}),

with W (h+1 x m) and V (n+1 x h) both adapted. With s the law's error
signal (``law_form``) and :math:`\\bar\\sigma'` the Jacobian of
:math:`\\bar\\sigma` (h+1 x h; its first row is zero):

.. math::

    \\dot W &= \\Gamma_w \\left[(\\bar\\sigma - \\bar\\sigma' V^T \\bar x)
        s^T - \\kappa \\|e\\| W\\right], \\\\
    \\dot V &= \\Gamma_v \\left[\\bar x\\, s^T W^T \\bar\\sigma'
        - \\kappa \\|e\\| V\\right].

The first terms cancel, in the Lyapunov derivative, the first-order
Taylor terms of :math:`W^{*T}\\bar\\sigma(V^{*T}\\bar x) - W^T
\\bar\\sigma(V^T \\bar x)`; the :math:`\\kappa` terms are Lewis et al.'s
e-modification, which bounds the weights against the remaining
higher-order terms (kappa = 0 by default).

Equations: `shl_update`/`shl_output` call the adaptive law's kernel
(`mrac_control.kernel.law_equations`) with the network's outputs as external
features, then add the Taylor correction of W and the derivative of V
(states ``V[i,k]`` after W, row-major). V starts at seeded random
values (a network with equal hidden units stays symmetric forever).

References
----------
.. [1] F. L. Lewis, A. Yesildirek and K. Liu, "Multilayer neural-net
   robot controller with guaranteed tracking performance", IEEE Trans.
   Neural Networks 7(2):388-399, 1996.
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..kernel.jit import jitable
from .._validation import as_matrix, as_positive_int, as_positive_scalar
from .features import Features
from ..kernel.kernel import Kernel
from ..kernel.law_equations import (FEATURE_CODES, LAW_LAYOUT, law_output,
                                    law_sizes, law_update)
from ..kernel.layout import Layout, inner, matrix, nested, real

__all__ = ["SHLFeatures", "shl", "shl_kernel", "shl_update", "shl_output",
           "shl_initial_V"]

#: The SHL law's parameter vector: the inner law's, then the learning
#: rate of V and the e-modification gain kappa.
SHL_LAYOUT = Layout("shl", nested("law", LAW_LAYOUT), real("gamma_v"),
                    real("shl_kappa"))
_S = SHL_LAYOUT.slots
_LAW = LAW_LAYOUT.slots
_law_static = LAW_LAYOUT.static


@dataclass(frozen=True)
class SHLFeatures(Features):
    """Features of a single-hidden-layer network, see `shl`.

    Built by `shl`; the parameters are its fields.

    Parameters
    ----------
    kind : str
        ``'shl'``.
    q : int
        Number of features, h + 1 (the bias unit first).
    centers, width, bias, func : None or bool
        Fields of `Features` that a network does not use (None, None,
        False, None).
    hidden : int
        Number h of sigmoid hidden units.
    gamma_v : float
        Learning rate of the hidden layer V.
    kappa : float
        Gain of the e-modification of both layers.
    V_0 : ndarray or None
        Initial hidden-layer weights, (n + 1) x h; None: drawn from
        `seed` when the law is built.
    seed : int
        Seed of the default V_0.
    """

    hidden: int = 1
    gamma_v: float = 1.0
    kappa: float = 0.0
    V_0: Optional[np.ndarray] = None
    seed: int = 0

    @property
    def code(self):
        """The inner law sees the network's outputs as external."""
        return FEATURE_CODES["external"]


def shl(n_hidden, *, gamma_v=1.0, kappa=0.0, V_0=None, seed=0):
    """Return single-hidden-layer network features (both layers adapt).

    Parameters
    ----------
    n_hidden : int
        Number h >= 1 of sigmoid hidden units; q = h + 1 features (a
        bias unit first).
    gamma_v : float, optional
        Learning rate > 0 of the hidden layer V (default 1). That of W
        is the law's ``gamma_w``.
    kappa : float, optional
        Gain >= 0 of the e-modification of both layers (default 0).
    V_0 : array_like, (n + 1, h), optional
        Initial hidden-layer weights; default normal with standard
        deviation 1/sqrt(n + 1), from `seed`.
    seed : int, optional
        Seed of the default V_0.

    Returns
    -------
    SHLFeatures
        For ``adaptive_law(..., features=...)``.
    """
    h = as_positive_int(n_hidden, "n_hidden")
    return SHLFeatures("shl", h + 1, hidden=h,
                       gamma_v=as_positive_scalar(gamma_v, "gamma_v"),
                       kappa=as_positive_scalar(kappa, "kappa",
                                                allow_zero=True),
                       V_0=None if V_0 is None else np.asarray(V_0, float),
                       seed=as_positive_int(seed, "seed", minimum=0))


def shl_initial_V(feats, n):
    """Return V_0 (n + 1 x h) of `feats` for n plant states."""
    if feats.V_0 is not None:
        return as_matrix(feats.V_0, "V_0", (n + 1, feats.hidden))
    rng = np.random.default_rng(feats.seed)
    return rng.normal(scale=1.0 / math.sqrt(n + 1), size=(n + 1, feats.hidden))


@jitable
def _network(xs, V):
    """Return xbar, sigma_bar and the Jacobian diagonal sigma(1-sigma)."""
    n = xs.size
    h = V.shape[1]
    xbar = np.ones(n + 1)
    xbar[1:] = xs
    z = V.T @ xbar
    sig = np.ones(h + 1)
    dsig = np.zeros(h)
    for k in range(h):
        value = 1.0 / (1.0 + math.exp(-z[k]))
        sig[k + 1] = value
        dsig[k] = value * (1.0 - value)
    return xbar, sig, dsig, z


@jitable
def _split(x, u, theta):
    """Return the inner law's theta, sizes, V and the extended input."""
    law = inner(theta, _S.law)
    n, m, p, q = law_sizes(law)
    h = q - 1
    nk = m * (n + p + q)
    V = x[nk:nk + (n + 1) * h].copy().reshape((n + 1, h))
    xbar, sig, dsig, z = _network(u[:n].copy(), V)
    ext = np.zeros(u.size + q)
    ext[:2 * n + p] = u[:2 * n + p]
    ext[2 * n + p:2 * n + p + q] = sig
    ext[2 * n + p + q:] = u[2 * n + p:]
    return law, n, m, p, q, h, nk, V, xbar, sig, dsig, z, ext


@jitable
def shl_update(t, x, u, theta, dx):
    """Write the derivative of [K1, K2, W, V]."""
    law, n, m, p, q, h, nk, V, xbar, sig, dsig, z, ext = _split(x, u, theta)
    law_update(t, x[:nk], ext, law, dx[:nk])
    on = 1.0
    if _law_static(law, _LAW.adapt_input):
        on = ext[2 * n + p + q]
    s = np.zeros(m)
    enorm = 0.0
    S = matrix(law, _LAW.S, m, n)
    for i in range(n):
        d = u[i] - u[n + i]
        enorm += d * d
        for j in range(m):
            s[j] += S[j, i] * d
    enorm = math.sqrt(enorm)
    N = n + p + q
    gw = matrix(law, _LAW.gamma, N, N)[n + p:, n + p:].copy()
    W = x[m * (n + p):nk].copy().reshape((q, m))
    gamma_v, kappa = theta[_S.gamma_v], theta[_S.shl_kappa]
    corr = np.zeros(q)                       # sigma_bar' V^T xbar
    for k in range(h):
        corr[k + 1] = dsig[k] * z[k]
    dW = -gw @ (np.outer(corr, s) + kappa * enorm * W)
    Ws = W @ s                               # (q,)
    dV = np.zeros((n + 1, h))
    for i in range(n + 1):
        for k in range(h):
            dV[i, k] = gamma_v * (xbar[i] * Ws[k + 1] * dsig[k]
                                  - kappa * enorm * V[i, k])
    for k in range(q):
        for j in range(m):
            dx[m * (n + p) + k * m + j] += on * dW[k, j]
    for i in range(n + 1):
        for k in range(h):
            dx[nk + i * h + k] = on * dV[i, k]


@jitable
def shl_output(t, x, u, theta, y):
    """Write u = -K1 x + K2 r - W^T sigma_bar, then u_ad."""
    law, n, m, p, q, h, nk, V, xbar, sig, dsig, z, ext = _split(x, u, theta)
    law_output(t, x[:nk], ext, law, y)


def shl_kernel(base, feats):
    """Return the SHL law's `Kernel` around the inner law's `base`.

    Its parameter vector is `SHL_LAYOUT`: the inner law's and the
    python-control parameters ``gamma_v`` and ``shl_kappa``.
    """
    def values(params, horizon):
        return dict(law=base.pack(params, horizon),
                    gamma_v=as_positive_scalar(params["gamma_v"], "gamma_v"),
                    shl_kappa=as_positive_scalar(params["shl_kappa"], "kappa",
                                                 allow_zero=True))

    pack = SHL_LAYOUT.packing(values)
    return Kernel(shl_update, shl_output, pack)
