"""The matching condition of MRAC and matched reference models.

The Lyapunov argument of the paper's Sec. 3 (eqs. 27-41) silently
assumes that ideal gains exist with

.. math::

    A - B K_1^* = A_m, \\qquad B K_2^* = B_m .

This module computes the best (least-squares) K1*, K2*, says whether and
in which rows the conditions fail (for the paper's TWR model, row 2,
see :doc:`/paper_reading`), warns about it, and designs reference
models that do satisfy them.
"""

import warnings
from typing import NamedTuple

import control as ct
import numpy as np

from .lqr import lqr_gain
from .._validation import (as_matrix, as_poles, as_positive_scalar,
                          as_square_matrix, as_weight)
from ..blocks.refmodel import reference_model

__all__ = ["MatchingWarning", "IdealGains", "ideal_gains", "check_matching",
           "MatchedModel", "matched_reference_model"]


class MatchingWarning(UserWarning):
    """The plant cannot match the reference model (no exact K1*, K2*).

    The MRAC law still runs, but the Lyapunov proof of the paper's
    Sec. 3 does not cover it. Silence it with
    ``warnings.simplefilter('ignore', MatchingWarning)``.
    """


class IdealGains(NamedTuple):
    """Least-squares ideal gains and the residuals of matching.

    A named tuple, built by `ideal_gains`; the parameters are its fields.

    Parameters
    ----------
    K1 : ndarray, (m, n)
        :math:`K_1^* = B^+ (A - A_m)`.
    K2 : ndarray, (m, p)
        :math:`K_2^* = B^+ B_m`.
    residual_A : ndarray, (n, n)
        :math:`A - B K_1^* - A_m`; zero when the first condition holds.
    residual_B : ndarray, (n, p)
        :math:`B K_2^* - B_m`; zero when the second condition holds.
    rows_A, rows_B : tuple of int
        0-based indices of the rows of `residual_A` (`residual_B`) that
        are not zero (above the tolerance).
    matched : bool
        True when both conditions hold to the tolerance.
    tol : float
        The tolerance used.
    """

    K1: np.ndarray
    K2: np.ndarray
    residual_A: np.ndarray
    residual_B: np.ndarray
    rows_A: tuple
    rows_B: tuple
    matched: bool
    tol: float

    @property
    def unmatched_rows(self):
        """0-based rows where either condition fails, sorted."""
        return tuple(sorted(set(self.rows_A) | set(self.rows_B)))

    def message(self):
        """Describe the result in words, rows numbered from 1.

        Returns
        -------
        str
            Whether both conditions hold, or which rows fail and why.
        """
        if self.matched:
            return (f"matching conditions hold: A - B K1* = Am and "
                    f"B K2* = Bm (residuals within {self.tol:.3g})")
        parts = []
        for cond, rows, res in (("A - B K1* = Am", self.rows_A,
                                 self.residual_A),
                                ("B K2* = Bm", self.rows_B, self.residual_B)):
            if rows:
                shown = ", ".join(
                    f"row {i + 1} (residual norm "
                    f"{np.linalg.norm(res[i]):.4g})" for i in rows)
                parts.append(f"{cond} fails in {shown}")
        return ("matching conditions fail: " + "; ".join(parts)
                + ". No gains can change these rows (they lie outside the "
                "range of B), so the Lyapunov proof of the MRAC law does "
                "not cover this reference model; "
                "mrac_control.matched_reference_model designs one that "
                "matches.")


def ideal_gains(A, B, Am, Bm, *, tol=None):
    """Return the least-squares ideal gains and matching residuals.

    The matching conditions of MRAC are

    .. math::

        A - B K_1^* = A_m, \\qquad B K_2^* = B_m ;

    their least-squares solutions are
    :math:`K_1^* = B^+ (A - A_m)` and :math:`K_2^* = B^+ B_m`
    (computed with `numpy.linalg.lstsq`). The residuals
    :math:`(I - B B^+)(A - A_m)` and :math:`(B B^+ - I) B_m` are the
    parts no gain can reach; they vanish exactly when the conditions
    can hold. The paper (Sec. 3, eqs. 27-29) assumes they do.

    Parameters
    ----------
    A : array_like, (n, n)
        Plant state matrix.
    B : array_like, (n, m)
        Plant input matrix.
    Am : array_like, (n, n)
        Reference-model state matrix (not checked for stability here).
    Bm : array_like, (n, p)
        Reference-model input matrix.
    tol : float, optional
        A residual row counts as non-zero when its largest entry exceeds
        `tol`. Default ``1e-9 * max(1, |A|, |Am|, |Bm|)`` (largest
        absolute entries).

    Returns
    -------
    IdealGains
        K1, K2, the residuals, the failing rows (0-based) and `matched`;
        ``result.message()`` describes it with rows numbered from 1.

    Raises
    ------
    ValueError
        If the shapes do not agree or an entry is not finite.

    Examples
    --------
    The paper's TWR model (eq. 19 at u_b = 2, r_a = 0.5) cannot match
    Am = diag(-10, -2, -50): row 2 of B is zero.

    >>> A = [[0, 0.5, 0], [-0.5, 0, 2], [0, 0, 0]]
    >>> B = [[1, 0], [0, 0], [0, 1]]
    >>> res = mc.ideal_gains(A, B, np.diag([-10., -2, -50]), np.eye(3))
    >>> res.matched, res.unmatched_rows
    (False, (1,))
    """
    A = as_square_matrix(A, "A")
    n = A.shape[0]
    B = as_matrix(B, "B", shape=(n, None))
    Am = as_matrix(Am, "Am", shape=(n, n))
    Bm = as_matrix(Bm, "Bm", shape=(n, None))
    if tol is None:
        tol = 1e-9 * float(max(1.0, np.abs(A).max(), np.abs(Am).max(),
                               np.abs(Bm).max(initial=0.0)))
    else:
        tol = as_positive_scalar(tol, "tol", allow_zero=True)
    K1 = np.linalg.lstsq(B, A - Am, rcond=None)[0]
    K2 = np.linalg.lstsq(B, Bm, rcond=None)[0]
    res_A = A - B @ K1 - Am
    res_B = B @ K2 - Bm

    def rows(res):
        if res.size == 0:
            return ()
        return tuple(int(i) for i in
                     np.flatnonzero(np.abs(res).max(axis=1) > tol))

    rows_A, rows_B = rows(res_A), rows(res_B)
    return IdealGains(K1, K2, res_A, res_B, rows_A, rows_B,
                      not rows_A and not rows_B, tol)


def check_matching(A, B, Am, Bm, *, stacklevel=2):
    """Compute `ideal_gains` and warn when matching fails.

    Parameters
    ----------
    A, B, Am, Bm : array_like
        As in `ideal_gains`.
    stacklevel : int, optional
        Passed on to `warnings.warn` (2: the caller of this function).

    Returns
    -------
    IdealGains
        The ideal gains and the residuals (see `ideal_gains`).

    Warns
    -----
    MatchingWarning
        When a matching condition fails; the message names the rows,
        numbered from 1.
    """
    result = ideal_gains(A, B, Am, Bm)
    if not result.matched:
        warnings.warn(result.message(), MatchingWarning,
                      stacklevel=stacklevel + 1)
    return result


class MatchedModel(NamedTuple):
    """A reference model designed to satisfy the matching conditions.

    A named tuple, built by `matched_reference_model`; the parameters
    are its fields.

    Parameters
    ----------
    refmodel : control.StateSpace
        The reference model with :math:`A_m = A - B K`,
        :math:`B_m = B L` (see `reference_model`).
    K : ndarray, (m, n)
        The state feedback that built Am; it is the ideal K1*.
    L : ndarray, (m, p)
        The input gain that built Bm; it is the ideal K2*.
    """

    refmodel: object
    K: np.ndarray
    L: np.ndarray


def matched_reference_model(plant, method="place", *, poles=None, Q=None,
                            R=None, L=None, **kwargs):
    """Design a reference model that the plant can match exactly.

    .. math::

        A_m = A - B K, \\qquad B_m = B L

    so the ideal gains of the MRAC proof exist: :math:`K_1^* = K`,
    :math:`K_2^* = L`, and :math:`\\dot V = -e^T Q e \\le 0` holds
    along the closed loop (paper eqs. 29-41). K comes from
    `control.place` (eigenvalues of Am are `poles`) or from
    `control.lqr` (weights `Q`, `R`).

    Parameters
    ----------
    plant : control.StateSpace
        The plant, e.g. `mrac_control.twr.linearized_plant`.
    method : {'place', 'lqr'}, optional
        How K is designed. Default ``'place'``.
    poles : array_like, (n,), optional
        Required for ``'place'``: the eigenvalues of Am, all with
        negative real part (complex ones in conjugate pairs).
    Q : array_like, (n, n), optional
        State weight for ``'lqr'``; default identity. This is the LQR
        weight, not the Q of the Lyapunov equation.
    R : array_like, (m, m), optional
        Input weight for ``'lqr'``; default identity.
    L : array_like, (m, p), optional
        Input gain of the reference model; default identity (m x m), so
        r has as many entries as u.
    **kwargs
        Passed on to `reference_model` (``name``, signal names).

    Returns
    -------
    MatchedModel
        ``(refmodel, K, L)``.

    Raises
    ------
    ValueError
        If `method` is unknown, `poles` is missing or not in the open
        left half plane, a weight or `L` has the wrong shape, or an entry
        is not finite; `control.place` / `control.lqr` raise when the
        plant is not controllable (stabilisable) enough.

    Examples
    --------
    >>> plant = mc.twr.linearized_plant(2.0, 0.5)
    >>> model, K, L = mc.matched_reference_model(plant, poles=[-10, -2, -50])
    >>> bool(mc.ideal_gains(plant.A, plant.B, model.A, model.B).matched)
    True
    """
    if not isinstance(plant, ct.StateSpace):
        raise TypeError(f"plant: expected a control.StateSpace, got "
                        f"{type(plant).__name__}")
    A, B = np.asarray(plant.A, dtype=float), np.asarray(plant.B, dtype=float)
    n, m = B.shape
    if method == "place":
        if poles is None:
            raise ValueError("poles: required for method='place' (the "
                             "eigenvalues of Am)")
        poles = as_poles(poles, "poles", n)
        if Q is not None or R is not None:
            raise ValueError("Q, R: only used by method='lqr'")
        K = np.asarray(ct.place(A, B, poles), dtype=float)
    elif method == "lqr":
        if poles is not None:
            raise ValueError("poles: only used by method='place'")
        Q = as_weight(Q, "Q", n, definite=False)
        R = as_weight(R, "R", m)
        K = lqr_gain(A, B, Q, R)
    else:
        raise ValueError(f"method: expected 'place' or 'lqr', got "
                         f"{method!r}")
    L = np.eye(m) if L is None else as_matrix(L, "L", shape=(m, None))
    model = reference_model(A - B @ K, B @ L, **kwargs)
    return MatchedModel(model, K, L)
