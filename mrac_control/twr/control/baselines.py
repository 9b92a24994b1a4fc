"""Baseline tracking laws that take the adaptive law's place.

Three classical controllers of the posture error, each a python-control
block with outputs ``u[0], u[1]`` (``u_1 = u_b - u_a``, ``u_2 = r_b -
r_a``, eq. 19), so that `tracking_loop` accepts it in place of the MRAC
law with no other change:

- `lqr_law` -- state feedback from `control.lqr` on the linearised
  plant of eq. 19 at the operating point (u_b, r_a = r_b);
- `place_law` -- state feedback from `control.place` on the same plant;
- `kanayama_law` -- the nonlinear tracking law of Kanayama et al. (1990).
"""

import control as ct
import numpy as np

from ...design.lqr import lqr_gain
from ...kernel.jit import jitable
from ..._validation import (as_matrix, as_poles, as_positive_scalar, as_vector,
                           as_weight, check_system_keywords)
from .controller_blocks import ControllerBlocks
from .registry import register
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import Layout, array, matrix, real, size
from ..models.posture import ERROR_LABELS, linearized_plant

__all__ = ["lqr_law", "place_law", "kanayama_law", "LQR_Q", "LQR_R",
           "KANAYAMA_GAINS", "state_feedback_output", "kanayama_output",
           "kanayama_terms",
           "state_feedback_block", "STATE_FEEDBACK_LAYOUT",
           "KANAYAMA_LAYOUT"]

#: Default LQR state weight on (x_e, y_e, psi_e): 1 per m^2 and per rad^2.
LQR_Q = np.diag([1.0, 1.0, 1.0])
#: Default LQR input weight on (u_1, u_2): 1 per (m/s)^2 and per (rad/s)^2.
LQR_R = np.diag([1.0, 1.0])
#: Default gains of `kanayama_law`: Kx [1/s], Ky [1/m^2], Ktheta [1/m].
KANAYAMA_GAINS = {"Kx": 10.0, "Ky": 64.0, "Ktheta": 16.0}
#: The parameter vector of `kanayama_law`: its three gains (> 0).
KANAYAMA_LAYOUT = Layout("kanayama", *(real(key, check=as_positive_scalar)
                                       for key in KANAYAMA_GAINS))
_K = KANAYAMA_LAYOUT.slots


def _operating_plant(u_b, r_b):
    """Return the plant of eq. 19 at (u_b, r_a = r_b), if controllable."""
    u_b = as_vector(u_b, "u_b", 1)[0]
    r_b = as_vector(r_b, "r_b", 1)[0]
    plant = linearized_plant(u_b, r_b)
    ctrb = ct.ctrb(plant.A, plant.B)
    if np.linalg.matrix_rank(ctrb) < 3:
        raise ValueError(f"u_b, r_b: the linearised plant is not "
                         f"controllable at u_b = {u_b}, r_b = {r_b}; the "
                         f"reference robot must move (u_b or r_b not 0)")
    return plant


#: The parameter vector of `state_feedback_block`: the gain K, its
#: sizes read off its shape.
STATE_FEEDBACK_LAYOUT = Layout("state_feedback", size("rows"), size("cols"),
                               array("K", "rows", "cols", check=as_matrix))
_S = STATE_FEEDBACK_LAYOUT.slots
_static = STATE_FEEDBACK_LAYOUT.static


@jitable
def state_feedback_output(t, x, u, theta, y):
    """Write y = -K u; theta: `STATE_FEEDBACK_LAYOUT`."""
    rows = _static(theta, _S.rows)
    cols = _static(theta, _S.cols)
    K = matrix(theta, _S.K, rows, cols)
    for j in range(rows):
        acc = 0.0
        for i in range(cols):
            acc += K[j, i] * u[i]
        y[j] = -acc


_STATE_FEEDBACK = Kernel(None, state_feedback_output,
                         STATE_FEEDBACK_LAYOUT.packing(None))


def state_feedback_block(K, **kwargs):
    """Return the static block u = -K x with K in ``params['K']``.

    As `control.create_statefbk_iosystem`, the gain is a python-control
    parameter: ``input_output_response(..., params={'K': K2})`` runs
    with another gain. Defaults: inputs ``x_e, y_e, psi_e``, outputs
    ``u[0], u[1]``.
    """
    K = as_matrix(K, "K")
    kwargs.setdefault("inputs", list(ERROR_LABELS))
    kwargs.setdefault("outputs", [f"u[{j}]" for j in range(K.shape[0])])
    return kernel_system(_STATE_FEEDBACK, {"K": K}, **kwargs)


def _gain_block(K, kwargs, name):
    """Return the static block u = -K (x_e, y_e, psi_e)."""
    kwargs.setdefault("name", name)
    return state_feedback_block(K, **kwargs)


def lqr_law(u_b, r_b, Q=None, R=None, **kwargs):
    """Create the LQR state feedback of the posture error.

    The gain minimises :math:`\\int_0^\\infty (x^T Q x + u^T R u)\\,dt`
    for the linearised plant of eq. 19 at the operating point
    (u_b, r_a = r_b), computed by `control.lqr`:

    .. math::

        u = -K x, \\qquad K = R^{-1} B^T S, \\qquad
        A^T S + S A - S B R^{-1} B^T S + Q = 0

    with x = (x_e, y_e, psi_e) and u = (u_b - u_a, r_b - r_a).

    Parameters
    ----------
    u_b, r_b : float
        Velocities of the reference robot at the operating point; not
        both zero (the plant is then not controllable).
    Q : float or array_like (3, 3), optional
        Symmetric positive semidefinite state weight; a scalar q means
        q I. Default `LQR_Q` = I: an error of 1 m or 1 rad costs as much
        as a correction of 1 m/s or 1 rad/s.
    R : float or array_like (2, 2), optional
        Symmetric positive definite input weight. Default `LQR_R` = I.
    **kwargs
        Passed on to `control.ss`. Defaults: name ``'lqr'``, inputs
        ``x_e, y_e, psi_e``, outputs ``u[0], u[1]``.

    Returns
    -------
    control.NonlinearIOSystem
        Static gain block u = -K x; ``params['K']`` holds K (2 x 3).

    Raises
    ------
    ValueError
        If a weight has the wrong shape or sign, or (u_b, r_b) = (0, 0).
    """
    check_system_keywords(kwargs, lqr_law, refuse_dt=False)
    plant = _operating_plant(u_b, r_b)
    Q = as_weight(Q, "Q", 3, LQR_Q, definite=False)
    R = as_weight(R, "R", 2, LQR_R)
    return _gain_block(lqr_gain(plant.A, plant.B, Q, R), kwargs, "lqr")


def place_law(u_b, r_b, poles, **kwargs):
    """Create the pole-placement state feedback of the posture error.

    The gain puts the eigenvalues of the linearised closed loop (eq. 19
    at the operating point (u_b, r_a = r_b)) at `poles`, computed by
    `control.place`:

    .. math::

        u = -K x, \\qquad \\operatorname{eig}(A - B K) = \\{p_1, p_2, p_3\\}

    with x = (x_e, y_e, psi_e) and u = (u_b - u_a, r_b - r_a). The
    scenario factory ``'place'`` uses the eigenvalues of the reference
    model Am, so that pole placement and MRAC aim at the same poles.

    Parameters
    ----------
    u_b, r_b : float
        Velocities of the reference robot at the operating point; not
        both zero.
    poles : array_like, (3,)
        Desired closed-loop poles: negative real parts, complex ones in
        conjugate pairs, none repeated more than twice (rank B = 2).
    **kwargs
        Passed on to `control.ss`. Defaults: name ``'place'``, inputs
        ``x_e, y_e, psi_e``, outputs ``u[0], u[1]``.

    Returns
    -------
    control.NonlinearIOSystem
        Static gain block u = -K x; ``params['K']`` holds K (2 x 3).

    Raises
    ------
    ValueError
        If `poles` is not 3 stable poles that can be placed, or
        (u_b, r_b) = (0, 0).
    """
    check_system_keywords(kwargs, place_law, refuse_dt=False)
    plant = _operating_plant(u_b, r_b)
    poles = as_poles(poles, "poles", 3)
    try:
        K = ct.place(plant.A, plant.B, poles)
    except ValueError as exc:
        raise ValueError(f"poles: cannot be placed ({exc})") from None
    try:
        K = as_matrix(np.asarray(K), "K")
    except ValueError as exc:     # the poles are numbers, their gain not
        raise ValueError(f"poles: give the gain K, and {exc}") from None
    return _gain_block(K, kwargs, "place")


def kanayama_law(Kx=None, Ky=None, Ktheta=None, **kwargs):
    """Create the nonlinear tracking law of Kanayama et al. (1990).

    Robot A is commanded from the posture error and the reference
    velocity:

    .. math::

        u_a &= u_b \\cos\\psi_e + K_x x_e \\\\
        r_a &= r_b + u_b (K_y y_e + K_\\theta \\sin\\psi_e)

    expressed, like the other laws, as the inputs of eq. 19:

    .. math::

        u_1 &= u_b - u_a = u_b (1 - \\cos\\psi_e) - K_x x_e \\\\
        u_2 &= r_b - r_a = -u_b (K_y y_e + K_\\theta \\sin\\psi_e)

    (r_b cancels, so the block does not read it). Linearised about zero
    error on a straight line (r_b = 0) the loop has the poles -Kx and
    the roots of :math:`s^2 + u_b K_\\theta s + u_b^2 K_y`; the defaults
    Kx = 10 1/s, Ky = 64 1/m^2, Ktheta = 16 1/m (the values usually
    quoted from the paper) make that pair critically damped
    (:math:`K_\\theta = 2\\sqrt{K_y}`), at -16 1/s for u_b = 2 m/s.

    Parameters
    ----------
    Kx, Ky, Ktheta : float, optional
        Positive gains; defaults in `KANAYAMA_GAINS`.
    **kwargs
        Passed on to `control.nlsys`. Defaults: name ``'kanayama'``,
        inputs ``x_e, y_e, psi_e, u_b``, outputs ``u[0], u[1]``.

    Returns
    -------
    control.NonlinearIOSystem
        Static block; its ``params`` are the gains ``Kx``, ``Ky``,
        ``Ktheta``.

    References
    ----------
    Y. Kanayama, Y. Kimura, F. Miyazaki, T. Noguchi, "A stable tracking
    control method for an autonomous mobile robot", Proc. IEEE Int.
    Conf. Robotics and Automation, 1990, pp. 384-389.
    """
    check_system_keywords(kwargs, kanayama_law, refuse_dt=False)
    gains = _kanayama_gains(Kx, Ky, Ktheta)
    kwargs.setdefault("name", "kanayama")
    kwargs.setdefault("inputs", [*ERROR_LABELS, "u_b"])
    kwargs.setdefault("outputs", ["u[0]", "u[1]"])
    return kernel_system(_KANAYAMA, gains, **kwargs)


@jitable
def kanayama_terms(x_e, y_e, psi_e, u_b, Kx, Ky, Ktheta):
    """Return Kanayama's (u_1, u_2) = (u_b - u_a, r_b - r_a), both laws'."""
    return (u_b * (1.0 - np.cos(psi_e)) - Kx * x_e,
            -u_b * (Ky * y_e + Ktheta * np.sin(psi_e)))


def _kanayama_gains(Kx, Ky, Ktheta):
    """Return the gains by name: `KANAYAMA_GAINS` for None, else checked."""
    given = {"Kx": Kx, "Ky": Ky, "Ktheta": Ktheta}
    return {key: KANAYAMA_GAINS[key] if value is None
            else as_positive_scalar(value, key)
            for key, value in given.items()}


@jitable
def kanayama_output(t, x, u, theta, y):
    """Write `kanayama_terms` for u = (x_e, y_e, psi_e, u_b).

    theta: `KANAYAMA_LAYOUT`.
    """
    y[0], y[1] = kanayama_terms(u[0], u[1], u[2], u[3], theta[_K.Kx],
                                theta[_K.Ky], theta[_K.Ktheta])


_KANAYAMA = Kernel(None, kanayama_output, KANAYAMA_LAYOUT.packing(None))


@register("lqr")
def lqr_controller(scenario, Q=None, R=None, name="lqr"):
    """The LQR baseline: `lqr_law` (`Q`, `R`) at the operating point."""
    scenario = scenario.check()
    law = lqr_law(*scenario.operating_point(), Q=Q, R=R, name=name)
    return ControllerBlocks((law,), {})


@register("place")
def place_controller(scenario, poles=None, name="place"):
    """The pole-placement baseline: `place_law`, default poles eig(Am)."""
    scenario = scenario.check()
    if poles is None:
        poles = np.linalg.eigvals(scenario.Am)
    law = place_law(*scenario.operating_point(), poles, name=name)
    return ControllerBlocks((law,), {})


@register("kanayama")
def kanayama_controller(scenario, Kx=None, Ky=None, Ktheta=None,
                        name="kanayama"):
    """The Kanayama et al. (1990) baseline: `kanayama_law` (no design)."""
    scenario.check()
    return ControllerBlocks((kanayama_law(Kx, Ky, Ktheta, name=name),), {})
