"""The MIT rule for a first-order SISO plant (Astrom & Wittenmark 5.2).

Plant :math:`\\dot y = -a y + b u`, model :math:`\\dot y_m = -a_m y_m +
b_m r`, control :math:`u = \\theta_1 r - \\theta_2 y`. The MIT rule
moves the parameters down the gradient of :math:`e^2/2`,
:math:`e = y - y_m`; with the sensitivity derivatives approximated by
the filter :math:`a_m / (s + a_m)` (the approximation
:math:`s + a + b \\theta_2 \\approx s + a_m` of Astrom & Wittenmark,
Example 5.2):

.. math::

    \\dot r_f &= a_m (r - r_f), \\qquad \\dot y_f = a_m (y - y_f), \\\\
    \\dot\\theta_1 &= -\\gamma\\, \\operatorname{sgn}(b)\\, r_f\\, e / N,
    \\qquad
    \\dot\\theta_2 = \\gamma\\, \\operatorname{sgn}(b)\\, y_f\\, e / N,

with N = 1 (the MIT rule) or :math:`N = \\alpha + r_f^2 + y_f^2` (the
normalised MIT rule, Astrom & Wittenmark Sec. 5.3), which makes the
adaptation speed independent of the signal amplitude.

References
----------
.. [1] K. J. Astrom and B. Wittenmark, *Adaptive Control*, 2nd ed.,
   Dover, 2008, Example 5.2 and Sec. 5.3.
"""

import numpy as np

from ..kernel.jit import jitable
from .._validation import as_positive_scalar, check_system_keywords
from ..kernel.kernel import Kernel, kernel_system
from ..kernel.layout import Layout, flag, real

__all__ = ["mit_rule_law"]

#: The parameter vector of `mit_rule_law`, named as its ``params``.
MIT_LAYOUT = Layout("mit_rule", real("mit_am"), real("mit_gamma"),
                    real("mit_sign_b"), flag("mit_normalised"),
                    real("mit_alpha"))
_L = MIT_LAYOUT.slots
_static = MIT_LAYOUT.static


@jitable
def mit_update(t, x, u, theta, dx):
    """Write the derivative of [r_f, y_f, theta1, theta2]."""
    am, gamma, sign_b = theta[_L.mit_am], theta[_L.mit_gamma], theta[
        _L.mit_sign_b]
    normalised, alpha = _static(theta, _L.mit_normalised), theta[_L.mit_alpha]
    y, ym, r = u[0], u[1], u[2]
    rf, yf = x[0], x[1]
    e = y - ym
    norm = alpha + rf * rf + yf * yf if normalised else 1.0
    dx[0] = am * (r - rf)
    dx[1] = am * (y - yf)
    dx[2] = -gamma * sign_b * rf * e / norm
    dx[3] = gamma * sign_b * yf * e / norm


@jitable
def mit_output(t, x, u, theta, y):
    """Write u = theta1 r - theta2 y."""
    y[0] = x[2] * u[2] - x[3] * u[0]


def mit_rule_law(am, *, gamma=1.0, sign_b=1.0, normalised=False, alpha=None,
                 theta_0=(0.0, 0.0), **kwargs):
    """Create the MIT-rule adaptive law of Astrom & Wittenmark 5.2.

    .. math::

        u = \\theta_1 r - \\theta_2 y, \\quad
        \\dot\\theta_1 = -\\gamma \\operatorname{sgn}(b)
            \\frac{a_m}{s + a_m}[r]\\, e / N, \\quad
        \\dot\\theta_2 = \\gamma \\operatorname{sgn}(b)
            \\frac{a_m}{s + a_m}[y]\\, e / N

    Parameters
    ----------
    am : float
        Pole of the reference model (> 0; the model is
        :math:`b_m / (s + a_m)`), also the sensitivity filter's.
    gamma : float, optional
        Adaptation gain > 0.
    sign_b : {1, -1}, optional
        Sign of the plant's high-frequency gain b.
    normalised : bool, optional
        Use :math:`N = \\alpha + r_f^2 + y_f^2` (default False: N = 1).
    alpha : float, optional
        Constant > 0 of the normalisation (default 1); only with
        ``normalised=True`` (the plain rule has no normalisation, so an
        `alpha` without it is refused rather than silently unused).
    theta_0 : (float, float), optional
        Initial (theta1, theta2); the law's declared initial state
        (`mrac_control.initial_state`) is [0, 0, theta1, theta2].
    **kwargs
        Passed on to `control.nlsys`. Defaults: ``name='mit'``, inputs
        ``y``, ``ym``, ``r``; output ``u``; states ``r_f``, ``y_f``,
        ``theta1``, ``theta2``.

    Returns
    -------
    control.NonlinearIOSystem
        Parameters ``mit_am``, ``mit_gamma``, ``mit_sign_b``,
        ``mit_normalised``, ``mit_alpha`` (e.g.
        ``input_output_response(..., params={'mit_gamma': 5.0})``).

    Raises
    ------
    ValueError
        If am, gamma or alpha is not positive, sign_b is not +-1, or
        alpha is given without ``normalised=True``.
    """
    check_system_keywords(kwargs, mit_rule_law)
    if sign_b not in (1, -1, 1.0, -1.0):
        raise ValueError(f"sign_b: expected 1 or -1, got {sign_b!r}")
    if not isinstance(normalised, bool):
        raise TypeError(f"normalised: expected a bool, got "
                        f"{type(normalised).__name__}")
    theta_0 = np.asarray(theta_0, dtype=float).reshape(-1)
    if theta_0.shape != (2,) or not np.all(np.isfinite(theta_0)):
        raise ValueError(f"theta_0: expected two finite numbers, got "
                         f"{theta_0.tolist()}")
    alpha_value = 1.0 if alpha is None else as_positive_scalar(alpha, "alpha")
    if alpha is not None and not normalised:
        raise ValueError(f"alpha: used only by the normalised rule; pass "
                         f"normalised=True with alpha={alpha!r}, or leave "
                         f"alpha out")
    params = {"mit_am": as_positive_scalar(am, "am"),
              "mit_gamma": as_positive_scalar(gamma, "gamma"),
              "mit_sign_b": float(sign_b), "mit_normalised": normalised,
              "mit_alpha": alpha_value}
    kwargs.setdefault("name", "mit")
    kwargs.setdefault("inputs", ["y", "ym", "r"])
    kwargs.setdefault("outputs", ["u"])
    kwargs.setdefault("states", ["r_f", "y_f", "theta1", "theta2"])
    return kernel_system(Kernel(mit_update, mit_output,
                                MIT_LAYOUT.packing(None)), params,
                         gains=list(kwargs["states"])[2:],
                         initial_state=np.concatenate([[0.0, 0.0], theta_0]),
                         **kwargs)
