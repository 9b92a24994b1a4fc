"""Astrom & Wittenmark Examples 5.2 (MIT rule) and 5.7 (Lyapunov rule).

The set-up of python-control's examples ``mrac_siso_mit.py`` and
``mrac_siso_lyapunov.py``: plant :math:`\\dot y = -y + 0.5 u`, model
:math:`\\dot y_m = -2 y_m + 2 r`, r a square wave of period 20 s
sampled every 0.1 s on [0, 100) (python-control interpolates it
linearly), all states starting at 0, adaptation gains 0.2, 1 and 5.
The ideal parameters are :math:`\\theta_1^* = k_r^* = b_m / b = 4` and
:math:`\\theta_2^* = -k_x^* = (a_m - a)/b = 2`.

- 5.2: `mrac_control.mit_rule_law` (sensitivity filters 2/(s+2)).
- 5.7: the Lyapunov rule :math:`\\dot\\theta_1 = -\\gamma r e`,
  :math:`\\dot\\theta_2 = \\gamma y e` is `mrac_control.adaptive_law` in
  the textbook form with B = 0.5 and P = 2 (Q = 8, so that
  :math:`B^T P = 1`): :math:`K_1 = \\theta_2`, :math:`K_2 = \\theta_1`.
"""

import control as ct
import numpy as np
import scipy.signal

from .._validation import as_positive_scalar
from ..blocks.law import adaptive_law
from ..blocks.mit_rule import mit_rule_law
from ..blocks.gains import initial_state
from ..sim.engines import DEFAULT_ATOL, DEFAULT_RTOL
from ..sim.response import simulate
from ._common import BenchmarkSummary, relative_error, window_rms

__all__ = ["astrom_time", "astrom_reference", "astrom_mit",
           "astrom_lyapunov", "ASTROM_GAMMAS"]

#: Adaptation gains python-control's examples run.
ASTROM_GAMMAS = (0.2, 1.0, 5.0)
_A, _B, _AM, _BM = -1.0, 0.5, -2.0, 2.0
_THETA_STAR = np.array([_BM / _B, -(_AM - _A) / _B])


def astrom_time(horizon=100.0, output_spacing=0.1):
    """Return the examples' time grid.

    ``numpy.arange(0, horizon, output_spacing)``.
    """
    return np.arange(0.0, as_positive_scalar(horizon, "horizon"),
                     as_positive_scalar(output_spacing, "output_spacing"))


def astrom_reference(t):
    """Return the square wave ``scipy.signal.square(2 pi 0.05 t)``."""
    return scipy.signal.square(2 * np.pi * 0.05 * np.asarray(t, dtype=float))


def _siso_blocks():
    plant = ct.ss(_A, _B, 1, 0, inputs=["u"], outputs=["y"], states=["y"],
                  name="plant")
    model = ct.ss(_AM, _BM, 1, 0, inputs=["r"], outputs=["ym"],
                  states=["ym"], name="refmodel")
    return plant, model


def _run(law, horizon, rtol, atol, name, theta_labels):
    plant, model = _siso_blocks()
    loop = ct.interconnect([plant, model, law], inputs=["r"],
                           outputs=["y", "ym", "u"], name="astrom")
    t = astrom_time(horizon)
    resp = simulate(loop, t, astrom_reference(t), initial_state(loop),
                    rtol=rtol, atol=atol)
    rows = [resp.state_labels.index(label) for label in theta_labels]
    theta = np.asarray(resp.states)[rows, -1]
    summary = BenchmarkSummary(
        name, window_rms(resp, ["y"], ["ym"], (t[-1] / 2, t[-1])),
        (t[-1] / 2, t[-1]), {"theta": theta}, {"theta": _THETA_STAR},
        {"theta": relative_error(theta, _THETA_STAR)})
    return resp, summary


def astrom_mit(gamma=1.0, *, horizon=100.0, normalised=False,
               rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL):
    """Simulate Example 5.2 (MIT rule) at adaptation gain `gamma`.

    Parameters
    ----------
    gamma : float, optional
        Adaptation gain, > 0. Default 1.
    horizon : float, optional
        Horizon (s). Default 100.
    normalised : bool, optional
        Use the normalised MIT rule (see `mrac_control.mit_rule_law`).
        Default False.
    rtol, atol : float, optional
        Tolerances of the solver (`scipy.integrate.solve_ivp`).

    Returns
    -------
    response : control.TimeResponseData
        Input r; outputs y, ym, u; states include ``mit_theta1``
        (:math:`k_r`) and ``mit_theta2`` (:math:`-k_x`).
    summary : BenchmarkSummary
        Error RMS over the second half; final (theta1, theta2) against
        (4, 2).
    """
    law = mit_rule_law(-_AM, gamma=gamma, normalised=normalised)
    return _run(law, horizon, rtol, atol, f"astrom_5.2/gamma={gamma}",
                ["mit_theta1", "mit_theta2"])


def astrom_lyapunov(gamma=1.0, *, horizon=100.0, rtol=DEFAULT_RTOL,
                    atol=DEFAULT_ATOL):
    """Simulate Example 5.7 (Lyapunov rule) at adaptation gain `gamma`.

    Parameters
    ----------
    gamma : float, optional
        Adaptation gain, > 0. Default 1.
    horizon : float, optional
        Horizon (s). Default 100.
    rtol, atol : float, optional
        Tolerances of the solver (`scipy.integrate.solve_ivp`).

    Returns
    -------
    response : control.TimeResponseData
        Input r; outputs y, ym, u; states ``mrac_K1[0,0]``
        (:math:`\\theta_2`) and ``mrac_K2[0,0]`` (:math:`\\theta_1`).
    summary : BenchmarkSummary
        As `astrom_mit`.
    """
    law = adaptive_law(_B, 2.0, K1_0=0.0, K2_0=0.0, gamma_x=gamma,
                       gamma_r=gamma, law_form="transpose",
                       inputs=["y", "ym", "r"], outputs=["u"], name="mrac")
    return _run(law, horizon, rtol, atol, f"astrom_5.7/gamma={gamma}",
                ["mrac_K2[0,0]", "mrac_K1[0,0]"])
