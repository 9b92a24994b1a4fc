"""Uncertainty features of the adaptive law.

A matched uncertainty :math:`B\\, W^{*T} \\phi(x)` is cancelled by the
adaptive term :math:`u_{ad} = W^T \\phi(x)` (``adaptive_law(...,
features=...)``), with q features phi:

===========================  ==============================================
``'bias'``                   :math:`\\phi = 1` (q = 1): a constant
                             disturbance, e.g. slip or a bias
``'states'``                 :math:`\\phi = x` (q = n)
`rbf` (centres, width)       Gaussian radial basis functions
                             :math:`\\phi_k = \\exp(-\\|x - c_k\\|^2 /
                             2 w^2)`, optionally followed by a 1
`external_features` (q)      q inputs ``phi[k]`` read from another block
`custom_features` (f, q)     a Python callable f(x) returning q numbers
`mrac_control.shl` (h)       a single-hidden-layer network whose hidden
                             layer adapts too (module `mrac_control.shl`)
===========================  ==============================================
"""

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .._validation import as_matrix, as_positive_scalar, as_positive_int
from ..kernel.law_equations import FEATURE_CODES

__all__ = ["Features", "rbf", "external_features", "custom_features",
           "resolve_features"]


@dataclass(frozen=True)
class Features:
    """The features phi(x) of an adaptive law.

    Built by `rbf`, `external_features`, `custom_features` (or from a
    name by `adaptive_law`); the parameters are its fields.

    Parameters
    ----------
    kind : str
        A key of `FEATURE_CODES` or ``'custom'``.
    q : int
        Number of features.
    centers : ndarray or None
        RBF centres (q_c x n).
    width : float or None
        RBF width w.
    bias : bool
        RBF features end with a constant 1.
    func : callable or None
        The callable of custom features.
    """

    kind: str
    q: int
    centers: Optional[np.ndarray] = None
    width: Optional[float] = None
    bias: bool = False
    func: Optional[Callable] = None

    @property
    def code(self):
        """The kernel's feature code (custom features are external)."""
        return FEATURE_CODES["external" if self.kind == "custom"
                             else self.kind]


def rbf(centers, width, bias=False):
    """Return Gaussian radial-basis-function features.

    .. math::

        \\phi_k(x) = \\exp\\left(-\\frac{\\|x - c_k\\|^2}{2 w^2}\\right),
        \\quad k = 1, \\dots, n_c \\quad (\\text{then } 1 \\text{ if bias})

    Parameters
    ----------
    centers : array_like, (n_c, n)
        Centres c_k, one per row (a 1D array: scalar states).
    width : float
        Width w > 0.
    bias : bool, optional
        Append a constant feature 1. Default False.

    Returns
    -------
    Features
        For ``adaptive_law(..., features=...)``: n_c features, or
        n_c + 1 with the bias.
    """
    c = np.asarray(centers, dtype=float)
    c = as_matrix(c.reshape(-1, 1) if c.ndim == 1 else c, "centers")
    w = as_positive_scalar(width, "width")
    if not isinstance(bias, bool):
        raise TypeError(f"bias: expected a bool, got {type(bias).__name__}")
    return Features("rbf", c.shape[0] + int(bias), centers=c, width=w,
                    bias=bias)


def external_features(q):
    """Return q features read from inputs ``phi[k]`` of the law.

    Parameters
    ----------
    q : int
        Number of features, >= 1.

    Returns
    -------
    Features
        The law gets inputs ``phi[0]`` ... ``phi[q-1]``, to be connected
        to a feature block.
    """
    return Features("external", as_positive_int(q, "q"))


def custom_features(phi, q):
    """Return features computed by a Python callable ``phi(x)``.

    The callable returns q numbers; the fast paths run such a law in
    Python (numba cannot compile an arbitrary callable).

    Parameters
    ----------
    phi : callable
        ``phi(x)`` of the plant state x (an n-vector), returning q
        numbers.
    q : int
        Number of features, >= 1.

    Returns
    -------
    Features
        For ``adaptive_law(..., features=...)``.
    """
    if not callable(phi):
        raise TypeError(f"phi: expected a callable phi(x), got "
                        f"{type(phi).__name__}")
    return Features("custom", as_positive_int(q, "q"), func=phi)


def resolve_features(features, n):
    """Return `Features` for an ``adaptive_law(features=...)`` value.

    Parameters
    ----------
    features : None, str or Features
        None (no features), ``'bias'``, ``'states'``, ``'external'``
        (not allowed: give `external_features` its size) or an object of
        `rbf`, `external_features`, `custom_features`.
    n : int
        Number of plant states.

    Returns
    -------
    Features or None
    """
    if features is None or features is False:
        return None
    if isinstance(features, Features):
        if features.kind == "rbf" and features.centers.shape[1] != n:
            raise ValueError(f"features: RBF centres have "
                             f"{features.centers.shape[1]} columns, the "
                             f"plant has {n} states")
        return features
    if features == "bias":
        return Features("bias", 1)
    if features == "states":
        return Features("states", n)
    if isinstance(features, str):
        raise ValueError(f"features: expected 'bias', 'states', rbf(...), "
                         f"external_features(q) or custom_features(phi, q), "
                         f"got {features!r}")
    raise TypeError(f"features: expected None, a name or Features, got "
                    f"{type(features).__name__}")
