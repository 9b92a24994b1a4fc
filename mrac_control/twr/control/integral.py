"""Baselines with integral action: LQI and Kanayama + integral.

A constant disturbance (wheel slip, a wheel-radius error, a heading-rate
bias) leaves a steady posture error under any static law. Integrating
the position errors removes it without adaptation, so these are the
fair baselines against which the adaptive laws are compared. Both
blocks integrate the body-frame position errors,

.. math::

    \\dot z = C x = (x_e, y_e), \\qquad x = (x_e, y_e, \\psi_e),

(two integrators for two inputs; with ``C`` selecting ``x_e`` and
``psi_e`` instead, an equilibrium with ``y_e != 0`` would remain), and
keep their gains in ``params``.

Given a robot's `mrac_control.twr.CommandLimits` (``limits=``), both
blocks also read ``u_b, r_b`` and stop integrating while the command
they produce, :math:`(u_b - u_1, r_b - u_2)`, is beyond a limit
(conditional integration): under clipped commands the integrals then
stay where they were instead of winding up.
"""

import control as ct
import numpy as np

from ...kernel.jit import jitable
from ..._validation import (as_matrix, as_positive_scalar, as_weight,
                           check_system_keywords)
from .controller_blocks import ControllerBlocks
from .registry import register
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import Layout, array, matrix, real
from .baselines import (KANAYAMA_GAINS, LQR_Q, LQR_R, _operating_plant,
                        _kanayama_gains, kanayama_terms)
from ..models.limits import LIMIT_FIELDS, limit_params, limited, windup_gate
from ..models.posture import ERROR_LABELS

__all__ = ["lqi_law", "lqi_gains", "kanayama_i_law", "INTEGRATED",
           "LQI_QI", "KANAYAMA_I_GAINS", "lqi_update", "lqi_output",
           "kanayama_i_update", "kanayama_i_output", "LQI_LAYOUT",
           "KANAYAMA_I_LAYOUT", "integrate_unless_clipped"]

#: Rows of x = (x_e, y_e, psi_e) that are integrated: the position errors.
INTEGRATED = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
#: Default LQI weight on the integrals of (x_e, y_e): 1 per (m s)^2.
LQI_QI = np.eye(2)
#: Default integral gains of `kanayama_i_law` for Kanayama's defaults:
#: Kix = Kx^2 / 4 (1/s^2), Kiy = Ky Ktheta / 4 (1/m^3).
KANAYAMA_I_GAINS = {"Kix": KANAYAMA_GAINS["Kx"] ** 2 / 4,
                    "Kiy": KANAYAMA_GAINS["Ky"] * KANAYAMA_GAINS["Ktheta"] / 4}


def lqi_gains(u_b, r_b, Q=None, R=None, Qi=None):
    """Return the LQI gains (K, Ki) at the operating point (u_b, r_b).

    `control.lqr` with ``integral_action=INTEGRATED`` on the plant of
    eq. 19, with the state weight ``blkdiag(Q, Qi)``.

    Parameters
    ----------
    u_b, r_b : float
        Operating point; not both zero.
    Q : float or array_like (3, 3), optional
        Weight on (x_e, y_e, psi_e); default `LQR_Q` (the LQR's).
    R : float or array_like (2, 2), optional
        Weight on (u_1, u_2); default `LQR_R` (the LQR's).
    Qi : float or array_like (2, 2), optional
        Weight on the integrals; default `LQI_QI`.

    Returns
    -------
    K : ndarray, (2, 3)
    Ki : ndarray, (2, 2)
    """
    plant = _operating_plant(u_b, r_b)
    Q = as_weight(Q, "Q", 3, LQR_Q, definite=False)
    R = as_weight(R, "R", 2, LQR_R)
    Qi = as_weight(Qi, "Qi", 2, LQI_QI, definite=False)
    Qa = np.block([[Q, np.zeros((3, 2))], [np.zeros((2, 3)), Qi]])
    try:
        K, _, _ = ct.lqr(plant, Qa, R, integral_action=INTEGRATED)
    except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
        raise ValueError(f"Qi: the LQI problem has no stabilising "
                         f"solution: {' '.join(str(exc).split())}") from None
    K = np.asarray(K, dtype=float)
    return K[:, :3], K[:, 3:]


def _check_inputs(inputs, count, factory):
    """Refuse an ``inputs=`` list the law's kernel would read past."""
    if len(inputs) != count:
        raise ValueError(f"inputs: {factory} reads {count} inputs here "
                         f"(the error{', u_b, r_b' if count == 5 else ''}"
                         f"...), got {len(inputs)}: {list(inputs)}")


@jitable
def integrate_unless_clipped(u, y, u_max, r_max, dz):
    """Write dz = (x_e, y_e), or 0 while the command is beyond a limit.

    The conditional integration of both laws: u = (x_e, y_e, psi_e,
    u_b, r_b), y the law's output (u_1, u_2), so the command is
    :math:`(u_b - u_1, r_b - u_2)` (`windup_gate`); without limits
    (`limited` false) u_b, r_b and y are not read (u may end before).
    """
    gate = 1.0
    if limited(u_max, r_max):
        gate = windup_gate(u[3] - y[0], u[4] - y[1], u_max, r_max)
    dz[0] = gate * u[0]
    dz[1] = gate * u[1]


#: The parameter vector of `lqi_law`: the gains K (2 x 3), Ki (2 x 2)
#: and the limits.
LQI_LAYOUT = Layout("lqi", array("lqi_K", 2, 3, check=as_matrix),
                    array("lqi_Ki", 2, 2, check=as_matrix), *LIMIT_FIELDS)
_Q = LQI_LAYOUT.slots


@jitable
def lqi_update(t, x, u, theta, dz):
    """Write dz, `integrate_unless_clipped`; theta: `LQI_LAYOUT`."""
    y = np.empty(2)
    lqi_output(t, x, u, theta, y)         # u = (x_e, y_e, psi_e[, u_b, r_b])
    integrate_unless_clipped(u, y, theta[_Q.limit_speed],
                             theta[_Q.limit_turn_rate], dz)


@jitable
def lqi_output(t, x, u, theta, y):
    """Write y = -K e - Ki z; theta: `LQI_LAYOUT`."""
    K, Ki = matrix(theta, _Q.lqi_K, 2, 3), matrix(theta, _Q.lqi_Ki, 2, 2)
    for j in range(2):
        acc = 0.0
        for i in range(3):
            acc += K[j, i] * u[i]
        for i in range(2):
            acc += Ki[j, i] * x[i]
        y[j] = -acc


_LQI = Kernel(lqi_update, lqi_output, LQI_LAYOUT.packing(None))


def lqi_law(u_b, r_b, Q=None, R=None, Qi=None, limits=None, **kwargs):
    """Create the LQR law with integral action on the position errors.

    .. math::

        \\dot z = (x_e, y_e), \\qquad u = -K x - K_i z, \\qquad
        [K\\; K_i] = \\operatorname{lqr}\\Big(
        \\begin{bmatrix} A & 0 \\\\ C & 0 \\end{bmatrix},
        \\begin{bmatrix} B \\\\ 0 \\end{bmatrix},
        \\operatorname{blkdiag}(Q, Q_i), R\\Big)

    the controller `control.create_statefbk_iosystem` builds with
    ``integral_action=C`` (reference zero), written as a kernel block so
    that the fast paths run it. See `lqi_gains` for the arguments.

    Parameters
    ----------
    u_b, r_b : float
        Operating point of the design.
    Q, R, Qi : float or array_like, optional
        LQR weights, see `lqi_gains`.
    limits : CommandLimits, optional
        The robot's limits: the integrators stop while the command is
        beyond them (the block then also reads ``u_b, r_b``).
    **kwargs
        Passed on to `control.nlsys`. Defaults: name ``'lqi'``, inputs
        ``x_e, y_e, psi_e`` (and ``u_b, r_b`` with `limits`), outputs
        ``u[0], u[1]``, states ``z[0], z[1]``.

    Returns
    -------
    control.NonlinearIOSystem
        Its ``params`` are ``lqi_K`` (2 x 3), ``lqi_Ki`` (2 x 2) and
        the limits ``limit_speed``, ``limit_turn_rate`` (0: none).

    Raises
    ------
    ValueError
        If a weight has the wrong shape or sign, or (u_b, r_b) = (0, 0).
    """
    check_system_keywords(kwargs, lqi_law)
    K, Ki = lqi_gains(u_b, r_b, Q, R, Qi)
    kwargs.setdefault("name", "lqi")
    kwargs.setdefault("inputs", list(ERROR_LABELS) + (
        [] if limits is None else ["u_b", "r_b"]))
    kwargs.setdefault("outputs", ["u[0]", "u[1]"])
    kwargs.setdefault("states", ["z[0]", "z[1]"])
    _check_inputs(kwargs["inputs"], 3 if limits is None else 5, "lqi_law")
    return kernel_system(_LQI, {"lqi_K": K, "lqi_Ki": Ki,
                                **limit_params(limits)}, **kwargs)


#: The parameter vector of `kanayama_i_law`: the five gains (> 0) and
#: the limits.
KANAYAMA_I_LAYOUT = Layout(
    "kanayama_i", *(real(key, check=as_positive_scalar)
                    for key in ("Kx", "Ky", "Ktheta", "Kix", "Kiy")),
    *LIMIT_FIELDS)
_K = KANAYAMA_I_LAYOUT.slots


@jitable
def kanayama_i_update(t, x, u, theta, dz):
    """Write dz for `kanayama_i_law`: `integrate_unless_clipped` of its u.

    u = (x_e, y_e, psi_e, u_b[, r_b]); theta: `KANAYAMA_I_LAYOUT`.
    """
    y = np.empty(2)
    kanayama_i_output(t, x, u, theta, y)
    integrate_unless_clipped(u, y, theta[_K.limit_speed],
                             theta[_K.limit_turn_rate], dz)


@jitable
def kanayama_i_output(t, x, u, theta, y):
    """Write Kanayama's (u_1, u_2) minus the integral terms.

    u = (x_e, y_e, psi_e, u_b); theta: `KANAYAMA_I_LAYOUT`.
    """
    u_1, u_2 = kanayama_terms(u[0], u[1], u[2], u[3], theta[_K.Kx],
                              theta[_K.Ky], theta[_K.Ktheta])
    y[0] = u_1 - theta[_K.Kix] * x[0]
    y[1] = u_2 - u[3] * u[3] * theta[_K.Kiy] * x[1]


_KANAYAMA_I = Kernel(kanayama_i_update, kanayama_i_output,
                     KANAYAMA_I_LAYOUT.packing(None))


def kanayama_i_law(Kx=None, Ky=None, Ktheta=None, Kix=None, Kiy=None,
                   limits=None, **kwargs):
    """Create Kanayama's law with integral action on the position errors.

    .. math::

        \\dot z &= (x_e, y_e) \\\\
        u_a &= u_b \\cos\\psi_e + K_x x_e + K_{ix} z_x \\\\
        r_a &= r_b + u_b (K_y y_e + K_\\theta \\sin\\psi_e)
              + u_b^2 K_{iy} z_y

    Linearised on a straight line the x channel is
    :math:`s^2 + K_x s + K_{ix}` and, with :math:`s = u_b \\sigma`, the
    y channel :math:`\\sigma^3 + K_\\theta \\sigma^2 + K_y \\sigma +
    K_{iy}`, stable for :math:`K_{iy} < K_\\theta K_y`. The defaults
    (`KANAYAMA_I_GAINS`) follow one rule: the x channel critically
    damped (:math:`K_{ix} = K_x^2/4`), the y channel at a quarter of its
    stability limit (:math:`K_{iy} = K_\\theta K_y / 4`).

    Parameters
    ----------
    Kx, Ky, Ktheta : float, optional
        Kanayama's gains (> 0); defaults in `KANAYAMA_GAINS`.
    Kix, Kiy : float, optional
        Integral gains (> 0); defaults by the rule above from the
        proportional gains.
    limits : CommandLimits, optional
        The robot's limits: the integrators stop while the command is
        beyond them (the block then also reads ``r_b``).
    **kwargs
        Passed on to `control.nlsys`. Defaults: name ``'kanayama_i'``,
        inputs ``x_e, y_e, psi_e, u_b`` (and ``r_b`` with `limits`),
        outputs ``u[0], u[1]``, states ``z[0], z[1]``.

    Returns
    -------
    control.NonlinearIOSystem
        Its ``params`` are the five gains and the limits
        ``limit_speed``, ``limit_turn_rate`` (0: none).

    Raises
    ------
    ValueError
        If a gain is not a positive number (the message names it).
    """
    check_system_keywords(kwargs, kanayama_i_law)
    gains = _kanayama_gains(Kx, Ky, Ktheta)
    gains["Kix"] = (gains["Kx"] ** 2 / 4 if Kix is None
                    else as_positive_scalar(Kix, "Kix"))
    gains["Kiy"] = (gains["Ky"] * gains["Ktheta"] / 4 if Kiy is None
                    else as_positive_scalar(Kiy, "Kiy"))
    kwargs.setdefault("name", "kanayama_i")
    kwargs.setdefault("inputs", [*ERROR_LABELS, "u_b"] + (
        [] if limits is None else ["r_b"]))
    kwargs.setdefault("outputs", ["u[0]", "u[1]"])
    kwargs.setdefault("states", ["z[0]", "z[1]"])
    _check_inputs(kwargs["inputs"], 4 if limits is None else 5,
                  "kanayama_i_law")
    return kernel_system(_KANAYAMA_I, {**gains, **limit_params(limits)},
                         **kwargs)


@register("lqi")
def lqi_controller(scenario, Q=None, R=None, Qi=None, name="lqi"):
    """LQR with integral action: `lqi_law` at the operating point.

    The weights of `lqr_law` on the error and the input, `LQI_QI` on
    the integrals of (x_e, y_e); the integrators start at zero and, with
    ``scenario.limits``, stop while the command is clipped.
    """
    scenario = scenario.check()
    law = lqi_law(*scenario.operating_point(), Q=Q, R=R, Qi=Qi,
                  limits=scenario.limits, name=name)
    return ControllerBlocks((law,), {name: np.zeros(2)})


@register("kanayama_i")
def kanayama_i_controller(scenario, name="kanayama_i", **gains):
    """Kanayama's law with integral action: `kanayama_i_law`.

    ``**gains`` are its ``Kx, Ky, Ktheta, Kix, Kiy``; the integrators
    start at zero and, with ``scenario.limits``, stop while the command
    is clipped.
    """
    law = kanayama_i_law(name=name, limits=scenario.check().limits, **gains)
    return ControllerBlocks((law,), {name: np.zeros(2)})
