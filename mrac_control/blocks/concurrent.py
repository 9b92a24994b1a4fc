"""Concurrent learning for the adaptive law (Chowdhary & Johnson 2010).

The adaptive law learns only along the current regressor; without
persistent excitation its gains stop anywhere on the set that fits the
data seen so far. Concurrent learning adds, to the instantaneous update
of `adaptive_law`, the error of the current gains on a stack of M
recorded points :math:`(\\bar\\phi_j, d_j)`:

.. math::

    \\dot\\Theta = (\\text{the law's update})
        - c \\sum_{j=1}^{M} (\\Theta \\bar\\phi_j - d_j)\\,
        \\bar\\phi_j^T \\Gamma,

where :math:`d_j` is what the ideal gains would give at the recorded
point, computed from the measured state derivative :math:`\\dot x_j`:

- with the nominal A known (``A=``; only W adapts by the stack, as in
  Chowdhary & Johnson): :math:`\\bar\\phi_j = [0; 0; \\phi(x_j)]`,
  :math:`d_j = B^+(\\dot x_j - A x_j) - u_j = W^{*T} \\phi(x_j)`;
- with the reference model (``Am=``, ``Bm=``; all of Theta):
  :math:`\\bar\\phi_j = [x_j; -r_j; \\phi(x_j)]`,
  :math:`d_j = B^+(\\dot x_j - A_m x_j - B_m r_j) - u_j = \\Theta^*
  \\bar\\phi_j` for a matched plant.

Then :math:`\\Theta \\bar\\phi_j - d_j = \\Delta\\Theta \\bar\\phi_j`, the
Lyapunov function of `adaptive_law` gains the term
:math:`-2c \\operatorname{tr}(M \\Delta\\Theta Z \\Delta\\Theta^T) \\le 0`
(:math:`Z = \\sum_j \\bar\\phi_j \\bar\\phi_j^T`, M = B'B or I), and once
Z is nonsingular the selected gains converge exponentially, with no
excitation of the current signals needed.

**The stack is memory, not an ODE state.** It lives in the law's
python-control parameter ``cl_stack`` (arrays ``(Phi, D)``); with a
given stack the law is an ordinary kernel block, pure and
numba-compilable, and the fast paths run it with that stack fixed (a
stack recorded earlier, or the empty default, which is the plain law).
Recording happens in `mrac_control.simulate` (its concurrent-learning
mode, python engine), which integrates the loop from one sample instant :math:`t_k = k T_s` to the
next, and at each instant offers the current point to the
`HistoryStack`, which keeps it when it differs enough from the last
point kept and, once full, when swapping it for a stored point raises
the stack's minimum singular value (Chowdhary & Johnson 2011). The
state derivative at the recorded point is the loop's right-hand side
at that instant (in simulation exact; on hardware a fixed-point
smoother supplies it). Each run starts from the stack in its
``params['cl_stack']`` (empty unless given): passing no stack resets
it; the final stack is ``response.history``.

References
----------
.. [1] G. Chowdhary and E. Johnson, "Concurrent learning for
   convergence in adaptive control without persistency of excitation",
   IEEE CDC 2010, pp. 3674-3679.
.. [2] G. Chowdhary and E. Johnson, "A singular value maximizing data
   recording algorithm for concurrent learning", ACC 2011.
"""

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..kernel.jit import jitable
from .._validation import (as_matrix, as_positive_int, as_positive_scalar,
                           as_square_matrix, check_hurwitz)
from ..kernel.kernel import Kernel
from ..kernel.law_equations import (LAW_LAYOUT, adapt_index, gain_index,
                                    law_output, law_sizes, law_update)
from ..kernel.layout import Layout, array, inner, matrix, nested, real, size

__all__ = ["ConcurrentLearning", "concurrent_learning", "HistoryStack",
           "concurrent_kernel", "cl_law_update", "cl_law_output",
           "check_concurrent"]

#: The parameter vector of a law with concurrent learning: the law's,
#: the stack's gain and its points Phi (count x N) and targets D
#: (count x m).
CL_LAYOUT = Layout("concurrent_learning", nested("law", LAW_LAYOUT),
                   real("cl_gain"), size("count", static=False), size("N"),
                   size("m"),
                   array("Phi", "count", "N"), array("D", "count", "m"))
_C = CL_LAYOUT.slots
_LAW = LAW_LAYOUT.slots
_law_static = LAW_LAYOUT.static


@dataclass(frozen=True)
class ConcurrentLearning:
    """Settings of concurrent learning, see `concurrent_learning`.

    Parameters
    ----------
    size : int
        Number M of points the history stack holds.
    sample_time : float
        Spacing (s) of the instants a point is offered to the stack.
    gain : float
        Weight c of the stack's term.
    threshold : float
        Novelty threshold of `HistoryStack.add`.
    A : ndarray or None
        Known nominal plant matrix (the stack corrects W only).
    Am, Bm : ndarray or None
        The reference model, when A is None (the stack corrects all of
        K1, K2 and W).
    """

    size: int
    sample_time: float
    gain: float
    threshold: float
    A: Optional[np.ndarray] = None
    Am: Optional[np.ndarray] = None
    Bm: Optional[np.ndarray] = None


def concurrent_learning(size=20, *, sample_time=0.1, gain=1.0,
                        threshold=0.01, A=None, Am=None, Bm=None):
    """Return concurrent-learning settings for `adaptive_law`.

    Parameters
    ----------
    size : int, optional
        Number M >= 1 of points the history stack holds (default 20).
    sample_time : float, optional
        Spacing (s) of the instants at which a point is offered to the
        stack (default 0.1).
    gain : float, optional
        Weight c > 0 of the stack's term (default 1).
    threshold : float, optional
        A point is considered only if
        :math:`\\|\\bar\\phi - \\bar\\phi_{last}\\|^2 / \\|\\bar\\phi\\|`
        reaches it (>= 0, default 0.01).
    A : array_like, (n, n), optional
        Known nominal plant matrix: the stack then corrects W only.
    Am, Bm : array_like, optional
        The reference model, when A is not given: the stack corrects
        all of K1, K2 and W.

    Returns
    -------
    ConcurrentLearning
        The checked settings, for ``adaptive_law(...,
        concurrent_learning=...)``.

    Raises
    ------
    ValueError
        If a number is out of range, neither A nor (Am, Bm) is given, or
        Am is not square and Hurwitz (a reference model).
    """
    size = as_positive_int(size, "size")
    sample_time = as_positive_scalar(sample_time, "sample_time")
    gain = as_positive_scalar(gain, "gain")
    threshold = as_positive_scalar(threshold, "threshold", allow_zero=True)
    if A is not None:
        if Am is not None or Bm is not None:
            raise ValueError("A, Am, Bm: give A (W only) or Am and Bm "
                             "(all gains), not both")
        return ConcurrentLearning(size, sample_time, gain, threshold,
                                  A=as_matrix(A, "A"))
    if Am is None or Bm is None:
        raise ValueError("A, Am, Bm: give the nominal A, or the reference "
                         "model Am and Bm")
    Am = as_square_matrix(Am, "Am")
    check_hurwitz(Am, "Am")
    return ConcurrentLearning(size, sample_time, gain, threshold, Am=Am,
                              Bm=as_matrix(Bm, "Bm", (Am.shape[0], None)))


def check_concurrent(spec, n, p):
    """Check `spec` against the law's sizes (n states, p references)."""
    if not isinstance(spec, ConcurrentLearning):
        raise TypeError(f"concurrent_learning: expected the result of "
                        f"concurrent_learning(...), got {type(spec).__name__}")
    if spec.A is not None:
        as_matrix(spec.A, "A", (n, n))
    else:
        as_matrix(spec.Am, "Am", (n, n))
        as_matrix(spec.Bm, "Bm", (n, p))


class HistoryStack:
    """The recorded points of concurrent learning (fixed size).

    Parameters
    ----------
    size : int
        Capacity M.
    N, m : int
        Length of the stacked regressor and number of inputs.
    threshold : float
        Novelty threshold of `add`.
    active : slice, optional
        The columns the points can fill (W's when only W is corrected);
        the singular values are those of these columns.
    """

    def __init__(self, size, N, m, threshold=0.0, active=None):
        self.size, self.threshold = size, threshold
        self.active = slice(0, N) if active is None else active
        self.Phi, self.D = np.zeros((0, N)), np.zeros((0, m))
        self._last = None

    def __len__(self):
        return self.Phi.shape[0]

    def min_singular_value(self, Phi=None):
        """Return the smallest singular value of the stack (0 if empty).

        Of the min(M, N) singular values of the M x N matrix of points.

        Parameters
        ----------
        Phi : ndarray, optional
            A trial matrix of points in place of the stack's own.

        Returns
        -------
        float
            The smallest singular value over the `active` columns.
        """
        Phi = self.Phi if Phi is None else Phi
        if Phi.shape[0] == 0:
            return 0.0
        return float(np.linalg.svd(Phi[:, self.active],
                                   compute_uv=False).min())

    def add(self, phibar, d):
        """Offer a point; return True if the stack changed.

        New points are appended until the stack is full; then a point
        replaces the stored one whose removal leaves the largest
        minimum singular value, if that beats the current one.

        Parameters
        ----------
        phibar : array_like, (N,)
            The stacked regressor of the point.
        d : array_like, (m,)
            Its target.

        Returns
        -------
        bool
            Whether the point was stored.
        """
        phibar, d = np.asarray(phibar, float), np.asarray(d, float)
        size = np.linalg.norm(phibar)
        if size == 0.0:
            return False
        if (self._last is not None and np.sum((phibar - self._last) ** 2)
                / size < self.threshold):
            return False
        self._last = phibar
        if len(self) < self.size:
            self.Phi, self.D = np.vstack([self.Phi, phibar]), np.vstack([self.D, d])
            return True
        best, where = self.min_singular_value(), None
        for i in range(self.size):
            trial = self.Phi.copy()
            trial[i] = phibar
            value = self.min_singular_value(trial)
            if value > best:
                best, where = value, i
        if where is None:
            return False
        self.Phi[where], self.D[where] = phibar, d
        return True

    def as_param(self):
        """Return the ``cl_stack`` parameter (copies of Phi and D).

        Returns
        -------
        tuple of ndarray
            ``(Phi, D)``, the points and their targets.
        """
        return (self.Phi.copy(), self.D.copy())


@jitable
def _cl_add(x, u, theta, dx):
    """Add the stack's term -c sum (Theta phi_j - d_j) phi_j' Gamma."""
    law = inner(theta, _C.law)
    n, m, p, q = law_sizes(law)
    N = n + p + q
    gain, count = theta[_C.cl_gain], int(theta[_C.count])
    if count == 0:
        return
    on = 1.0
    if _law_static(law, _LAW.adapt_input):
        on = u[adapt_index(law)]
    stack = np.empty((m, N))
    for j in range(m):
        for c in range(N):
            stack[j, c] = x[gain_index(j, c, n, m, p)]
    gamma = matrix(law, _LAW.gamma, N, N).copy()
    Phi = matrix(theta, _C.Phi, count, N).copy()
    D = matrix(theta, _C.D, count, m).copy()
    err = Phi @ stack.T - D
    rate = (-gain * on) * ((err.T @ Phi) @ gamma)
    for j in range(m):
        for c in range(N):
            dx[gain_index(j, c, n, m, p)] += rate[j, c]


@jitable
def cl_law_update(t, x, u, theta, dx):
    """Write the law's gain derivative plus the stack's term."""
    law_update(t, x, u, inner(theta, _C.law), dx)
    _cl_add(x, u, theta, dx)


@jitable
def cl_law_output(t, x, u, theta, y):
    """Write the law's outputs (the stack does not change them)."""
    law_output(t, x, u, inner(theta, _C.law), y)


def concurrent_kernel(base, spec, N, m):
    """Return the `Kernel` of a law with concurrent learning.

    Its parameter vector is `CL_LAYOUT`; the stack comes from the
    parameter ``cl_stack`` (empty: the plain law).
    """
    if not base.jit:
        raise ValueError("concurrent_learning: not available with "
                         "custom_features (use external_features)")

    def values(params, horizon):
        Phi, D = params.get("cl_stack") or (np.zeros((0, N)), np.zeros((0, m)))
        Phi = as_matrix(Phi, "cl_stack", (None, N)) if len(Phi) else np.zeros((0, N))
        D = as_matrix(D, "cl_stack", (Phi.shape[0], m)) if len(D) else np.zeros((0, m))
        return dict(law=base.pack(params, horizon), N=N, m=m,
                    cl_gain=params.get("cl_gain", spec.gain), Phi=Phi, D=D)

    pack = CL_LAYOUT.packing(values)
    return Kernel(cl_law_update, cl_law_output, pack)
