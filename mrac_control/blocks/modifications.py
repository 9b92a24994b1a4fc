"""Robust modifications of the MRAC adaptive law.

The paper's law (eqs. 39, 41) is a pure integrator of the tracking error:
with bounded disturbances or unmodelled dynamics its gains can drift
without bound (Rohrs et al., 1985; see `mrac_control.examples.rohrs`).
The classical cures, given as one object, ``adaptive_law(...,
modification=sigma_modification(0.1))``, are written here for the stacked gain matrix

.. math::

    \\Theta = [K_1 \\; K_2] \\in \\mathbb{R}^{m \\times (n+p)}, \\qquad
    \\phi = \\begin{bmatrix} x \\\\ -r \\end{bmatrix}, \\qquad
    u = -\\Theta \\phi = -K_1 x + K_2 r,

with the law's error signal and learning rate

.. math::

    s = (B^T B)^{-1} B^T P e, \\quad e = x - x_m, \\qquad
    \\Gamma = \\operatorname{blkdiag}(\\Gamma_x, \\Gamma_r).

In this notation the paper's law is :math:`\\dot\\Theta = s \\phi^T
\\Gamma` (its two halves are :math:`\\dot K_1 = s x^T \\Gamma_x` and
:math:`\\dot K_2 = -s r^T \\Gamma_r`), and each modification changes
that derivative:

========================  ===================================================
``'sigma'``               :math:`\\dot\\Theta = (s \\phi^T - \\sigma \\Theta)
                          \\Gamma` (Ioannou & Kokotovic, 1983)
``'e'``                   :math:`\\dot\\Theta = (s \\phi^T - \\sigma \\|s\\|
                          \\Theta) \\Gamma` (Narendra & Annaswamy, 1987)
``'projection'``          each row of :math:`\\Theta` kept in the ball of
                          radius ``bound`` (Pomet & Praly, 1992;
                          Lavretsky & Wise, 2013)
``'deadzone'``            :math:`\\dot\\Theta = \\mu(e)\\, s \\phi^T \\Gamma`,
                          :math:`\\mu = \\max(0, 1 - d/\\|e\\|)`
                          (Peterson & Narendra, 1982)
========================  ===================================================

References
----------
.. [1] P. A. Ioannou and P. V. Kokotovic, *Adaptive Systems with Reduced
   Models*, Lecture Notes in Control and Information Sciences 47,
   Springer, 1983.
.. [2] K. S. Narendra and A. M. Annaswamy, "A new adaptive law for
   robust adaptation without persistent excitation", IEEE Trans.
   Automatic Control 32(2):134-145, 1987.
.. [3] J.-B. Pomet and L. Praly, "Adaptive nonlinear regulation:
   estimation from the Lyapunov equation", IEEE Trans. Automatic
   Control 37(6):729-740, 1992.
.. [4] E. Lavretsky and K. A. Wise, *Robust and Adaptive Control with
   Aerospace Applications*, Springer, 2013 (the projection operator).
.. [5] B. B. Peterson and K. S. Narendra, "Bounded error adaptive
   control", IEEE Trans. Automatic Control 27(6):1161-1168, 1982.
.. [6] P. A. Ioannou and J. Sun, *Robust Adaptive Control*, Prentice
   Hall, 1996 (the continuous dead zone used here).
.. [7] C. E. Rohrs, L. Valavani, M. Athans and G. Stein, "Robustness of
   continuous-time adaptive control algorithms in the presence of
   unmodeled dynamics", IEEE Trans. Automatic Control 30(9):881-889,
   1985.
"""

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._validation import as_positive_scalar
from ..kernel.law_equations import MODIFICATION_CODES, theta_rate

__all__ = ["Modification", "SigmaModification", "EModification",
           "Projection", "DeadZone", "sigma_modification", "e_modification",
           "projection", "dead_zone", "MODIFICATIONS", "REMOVED_KEYWORDS",
           "as_modification", "refuse_removed_keywords",
           "kernel_modification"]


@dataclass(frozen=True)
class Modification:
    """Base class of the robust modifications of the adaptive law.

    A modification maps the stacked gains :math:`\\Theta` (m x q, q = n
    + p), the law's error signal :math:`s` (m), the regressor
    :math:`\\phi = [x; -r]` (q), the tracking error :math:`e` (n) and the
    learning rate :math:`\\Gamma` (q x q) to :math:`\\dot\\Theta`. The
    base class is the unmodified law :math:`\\dot\\Theta = s \\phi^T
    \\Gamma` (paper eqs. 39, 41).
    """

    name: ClassVar[str] = "none"

    @property
    def params(self):
        """The parameters as a dict (for tables and ``repr``)."""
        return dict(self.__dict__)

    def kernel_params(self):
        """Return (code, p1, p2) of the law's kernel (`theta_rate`).

        Returns
        -------
        tuple
            The modification's code in `MODIFICATION_CODES` and its two
            parameters as floats (0 where it has fewer).
        """
        values = [float(v) for v in self.params.values()]
        values += [0.0] * (2 - len(values))
        return (MODIFICATION_CODES[self.name], values[0], values[1])

    def rate(self, theta, s, phi, e, gamma):
        """Return the derivative of the stacked gains (m x q).

        Evaluated by `mrac_control.kernel.law_equations.theta_rate`, the function
        the adaptive law's block and the fast paths call.

        Parameters
        ----------
        theta : array_like, (m, N)
            The stacked gains :math:`\\Theta`.
        s : array_like, (m,)
            The law's error signal :math:`s = (B^T B)^{-1} B^T P e`.
        phi : array_like, (N,)
            The stacked regressor.
        e : array_like
            The tracking error e (the dead zone reads its norm).
        gamma : array_like, (N, N)
            The learning rate :math:`\\Gamma`.

        Returns
        -------
        ndarray, (m, N)
            :math:`\\dot\\Theta`.
        """
        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        m, N = theta.shape
        gamma = np.asarray(gamma, dtype=float)
        out = np.zeros(theta.size)
        # With n = N and p = 0 the law's gain layout is Theta row-major.
        theta_rate(*self.kernel_params(), theta.ravel(),
                   np.asarray(s, dtype=float),
                   np.asarray(phi, dtype=float) @ gamma,
                   np.asarray(e, dtype=float), gamma, N, m, 0,
                   out)
        return out.reshape(m, N)

    def check_gains(self, theta, name="K1_0, K2_0"):
        """Raise `ValueError` if gains `theta` are not admissible.

        Parameters
        ----------
        theta : array_like, (m, N)
            The initial stacked gains.
        name : str, optional
            The argument name the message starts with.
        """


@dataclass(frozen=True)
class SigmaModification(Modification):
    """Sigma-modification (leakage) of Ioannou & Kokotovic (1983).

    .. math::

        \\dot\\Theta = (s \\phi^T - \\sigma \\Theta) \\Gamma,
        \\qquad \\sigma \\ge 0

    A constant leak of the gains towards zero: the gain dynamics become
    exponentially stable in the absence of excitation, so bounded
    disturbances give bounded gains, at the price of a bias (the gains
    no longer converge to the ideal ones, even without disturbances).
    """

    sigma: float
    name: ClassVar[str] = "sigma"


@dataclass(frozen=True)
class EModification(Modification):
    """e-modification of Narendra & Annaswamy (1987).

    .. math::

        \\dot\\Theta = (s \\phi^T - \\sigma \\|s\\| \\Theta) \\Gamma,
        \\qquad \\sigma \\ge 0

    The leak is scaled by the size of the law's error signal
    :math:`s = (B^T B)^{-1} B^T P e` (Lavretsky & Wise write
    :math:`\\|e^T P B\\|`; the two agree when B has orthonormal columns,
    as the TWR's B of eq. 19 has), so it vanishes as the tracking error
    does and the ideal gains stay an equilibrium.
    """

    sigma: float
    name: ClassVar[str] = "e"



@dataclass(frozen=True)
class Projection(Modification):
    """Smooth projection operator (Pomet & Praly 1992).

    Applied to each row :math:`\\theta_j` of :math:`\\Theta` (the gains
    that make :math:`u_j`), with :math:`y_j = s_j \\phi` the unmodified
    direction, :math:`\\bar\\theta` = ``bound`` and
    :math:`\\varepsilon` = ``epsilon``:

    .. math::

        f(\\theta) &= \\frac{(1 + \\varepsilon)\\|\\theta\\|^2
                  - \\bar\\theta^2}{\\varepsilon \\bar\\theta^2}, \\qquad
        \\nabla f = \\frac{2 (1 + \\varepsilon)}{\\varepsilon
                  \\bar\\theta^2} \\theta \\\\
        \\dot\\theta_j &= \\begin{cases}
            \\Gamma y_j - f(\\theta_j)
            \\dfrac{\\nabla f^T \\Gamma y_j}{\\nabla f^T \\Gamma \\nabla f}
            \\Gamma \\nabla f
            & f(\\theta_j) > 0 \\text{ and } \\nabla f^T \\Gamma y_j > 0 \\\\
            \\Gamma y_j & \\text{otherwise.} \\end{cases}

    f = 0 on the sphere of radius :math:`\\bar\\theta/\\sqrt{1 +
    \\varepsilon}` and f = 1 on the sphere of radius
    :math:`\\bar\\theta`; between them (the boundary layer) the outward
    part of the update is removed progressively, and on the outer sphere
    :math:`\\dot f = (1 - f) \\nabla f^T \\Gamma y_j = 0`, so a row that
    starts with :math:`\\|\\theta_j\\| \\le \\bar\\theta` never leaves
    that ball. The update is continuous (no chattering for the ODE
    solver), and :math:`(\\theta - \\theta^*)^T \\Gamma^{-1}
    \\dot\\theta \\le (\\theta - \\theta^*)^T y` for any ideal
    :math:`\\theta^*` with :math:`f(\\theta^*) \\le 0`, so the Lyapunov
    argument of the unmodified law still holds.
    """

    bound: float
    epsilon: float = 0.1
    name: ClassVar[str] = "projection"

    def check_gains(self, theta, name="K1_0, K2_0"):
        norms = np.linalg.norm(np.atleast_2d(theta), axis=1)
        worst = int(np.argmax(norms))
        if norms[worst] > self.bound:
            raise ValueError(f"{name}: row {worst} of the stacked initial "
                             f"gains [K1 K2] has norm {norms[worst]:.4g}, "
                             f"outside the projection bound {self.bound:.4g}")


@dataclass(frozen=True)
class DeadZone(Modification):
    """Continuous dead zone on the error (Peterson & Narendra 1982).

    .. math::

        \\dot\\Theta = \\mu(e)\\, s \\phi^T \\Gamma, \\qquad
        \\mu(e) = \\max\\left(0, 1 - \\frac{d}{\\|e\\|}\\right)

    Adaptation stops while :math:`\\|e\\| \\le d` (the error is
    attributed to disturbances) and resumes continuously outside; for a
    scalar error :math:`\\mu e = e - d \\operatorname{sign} e` outside the
    zone, the continuous dead zone of Ioannou & Sun (1996). It bounds the
    gains only if d exceeds the error the disturbances and unmodelled
    dynamics cause, which must be known in advance.
    """

    width: float
    name: ClassVar[str] = "deadzone"


def sigma_modification(sigma):
    """Return the sigma-modification with leakage gain `sigma` >= 0.

    Parameters
    ----------
    sigma : float
        Leakage gain, >= 0; 0 is the unmodified law.

    Returns
    -------
    SigmaModification
        For ``adaptive_law(..., modification=...)``.
    """
    return SigmaModification(as_positive_scalar(sigma, "sigma",
                                                allow_zero=True))


def e_modification(sigma):
    """Return the e-modification with gain `sigma` >= 0.

    Parameters
    ----------
    sigma : float
        Gain of the leak, >= 0 (scaled by the error norm, see
        `EModification`); 0 is the unmodified law.

    Returns
    -------
    EModification
        For ``adaptive_law(..., modification=...)``.
    """
    return EModification(as_positive_scalar(sigma, "sigma", allow_zero=True))


def projection(bound, epsilon=0.1):
    """Return the projection operator keeping each gain row in a ball.

    See `Projection`.

    Parameters
    ----------
    bound : float
        Radius > 0 of the ball each row of [K1 K2] stays in.
    epsilon : float, optional
        Boundary-layer width > 0: the projection starts acting at norm
        ``bound / sqrt(1 + epsilon)``. Default 0.1.

    Returns
    -------
    Projection
        For ``adaptive_law(..., modification=...)``.
    """
    return Projection(as_positive_scalar(bound, "bound"),
                      as_positive_scalar(epsilon, "epsilon"))


def dead_zone(width):
    """Return the dead zone of half-width `width` >= 0 on ``||e||``.

    Parameters
    ----------
    width : float
        Half-width d of the zone, >= 0 (see `DeadZone`); 0 is the
        unmodified law.

    Returns
    -------
    DeadZone
        For ``adaptive_law(..., modification=...)``.
    """
    return DeadZone(as_positive_scalar(width, "width", allow_zero=True))


#: Modification factories by name (the names of `MODIFICATION_CODES`).
MODIFICATIONS = {"sigma": sigma_modification, "e": e_modification,
                 "projection": projection, "deadzone": dead_zone}

#: What to pass in place of the modification keywords the law no longer
#: takes: a modification is given as one object.
REMOVED_KEYWORDS = {
    "sigma": "modification=mc.sigma_modification(sigma) (or "
             "mc.e_modification(sigma))",
    "bound": "modification=mc.projection(bound)",
    "epsilon": "modification=mc.projection(bound, epsilon)",
    "width": "modification=mc.dead_zone(width)",
}


def refuse_removed_keywords(keywords, owner):
    """Raise `TypeError` for a keyword of `REMOVED_KEYWORDS`.

    Parameters
    ----------
    keywords : iterable of str
        The keywords a caller passed.
    owner : str
        The function (or option dict) they were passed to.

    Raises
    ------
    TypeError
        Naming the first removed keyword and what to pass instead.
    """
    for key in keywords:
        if key in REMOVED_KEYWORDS:
            raise TypeError(f"{key}: not a keyword of {owner}; a "
                            f"modification is one object, pass "
                            f"{REMOVED_KEYWORDS[key]}")


def as_modification(modification, name="modification"):
    """Return a modification checked: None or a `Modification` object.

    Parameters
    ----------
    modification : None or Modification
        None (the paper's law), or an object made by
        `sigma_modification`, `e_modification`, `projection` or
        `dead_zone`.
    name : str, optional
        The argument name the message starts with.

    Returns
    -------
    Modification or None

    Raises
    ------
    TypeError
        If `modification` is a name (the message says which factory to
        call) or has another type.
    """
    if modification is None or isinstance(modification, Modification):
        return modification
    if isinstance(modification, str):
        factory = MODIFICATIONS.get(modification)
        hint = (f"mc.{factory.__name__}(...)" if factory is not None else
                "one of " + ", ".join(f"mc.{f.__name__}(...)"
                                      for f in MODIFICATIONS.values()))
        raise TypeError(f"{name}: a modification is an object with its "
                        f"parameters, not the name {modification!r}; pass "
                        f"{hint}")
    raise TypeError(f"{name}: expected None or a Modification (e.g. "
                    f"mc.sigma_modification(0.1)), got "
                    f"{type(modification).__name__}")


def kernel_modification(modification):
    """Return (code, p1, p2) of a modification or None for the kernel."""
    if modification is None:
        return (MODIFICATION_CODES["none"], 0.0, 0.0)
    return modification.kernel_params()
