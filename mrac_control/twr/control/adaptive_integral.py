"""MRAC with integral action on the position errors: ``'mrac_integral'``.

A skid-steer robot slips sideways when it turns: the tracked point moves
with a lateral velocity v the kinematic model (eq. 15) does not have.
On a circle that is a constant disturbance on the ``y_e`` row of the
error dynamics, where B of eq. 19 has no input. Its equilibrium holds
the heading off by the slip angle, :math:`\\psi_e = -v/u_b`, and a law
whose steady output must then be zero leaves a position error:

- any static law (``'mrac'``, ``'mrac_matched'``, LQR) ends where
  :math:`K_1 x = 0` with :math:`\\psi_e \\ne 0`, so :math:`x_e` or
  :math:`y_e` is not zero;
- the bias feature of ``'mrac_bias'`` and ``'mrac_matched_bias'``
  integrates the law's error signal :math:`s = S e` (S = (B^T B)^{-1}
  B^T P, 2 x 3); it stops where s = 0, which leaves e anywhere on the
  line ker S, and the slip puts it there (on the Bullet Husky's circle
  at 0.8 m/s: :math:`y_e` = -2.6 cm, -3.8 cm with the PI inner loop).

The remedy of Lavretsky & Wise (2013, ch. 10: MRAC with integral
feedback) is to integrate the tracked outputs, here the position errors
:math:`\\dot z = (x_e, y_e)` as `mrac_control.twr.lqi_law` does, and to
run the MRAC on the augmented state :math:`x = (x_e, y_e, \\psi_e, z)`:
any equilibrium of the loop has :math:`x_e = y_e = 0`, whatever the
gains have learned. The reference model is the LQI closed loop at the
scenario's operating point (`mrac_control.twr.lqi_gains`):

.. math::

    A_m = \\begin{bmatrix} A & 0 \\\\ C & 0 \\end{bmatrix}
          - \\begin{bmatrix} B \\\\ 0 \\end{bmatrix} [K\\; K_i], \\qquad
    B_m = \\begin{bmatrix} B \\\\ 0 \\end{bmatrix},

so the matching condition holds with :math:`K_1^* = [K\\; K_i]`,
:math:`K_2^* = I`, where the gains start; the law adapts them for what
the linear model does not have. With the robot's limits
(``scenario.limits``) the integrators stop while the demand is beyond
them (conditional integration, as in the integral baselines).
"""

import control as ct
import numpy as np

from ...blocks.gains import initial_state
from ...blocks.law import adaptive_law
from ...blocks.refmodel import lyapunov_matrix, reference_model
from ...kernel.jit import jitable
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import Layout
from ..models.limits import DEFICIT_OUTPUTS, LIMIT_FIELDS, limit_params
from ..models.posture import ERROR_LABELS, linearized_plant
from .controller_blocks import ControllerBlocks
from .integral import INTEGRATED, integrate_unless_clipped, lqi_gains
from .mrac import law_options, with_adapt_input
from .registry import register

__all__ = ["integral_augmented_model", "position_integrator",
           "integral_design_weights", "INTEGRATOR_LAYOUT", "ERROR_SCALE"]

#: Bryson's rule for the design of `mrac_integral_controller`: the error
#: (0.1 m, 0.1 m, 0.1 rad) and integral (0.1 m s) at which a correction
#: may use a whole limit: weights 1 / 0.1^2 = 100.
ERROR_SCALE = 0.1

#: The parameter vector of `position_integrator`: the limits.
INTEGRATOR_LAYOUT = Layout("mrac_integrator", *LIMIT_FIELDS)
_S = INTEGRATOR_LAYOUT.slots
_INPUTS = list(ERROR_LABELS) + ["u_b", "r_b", "u[0]", "u[1]"]


@jitable
def _integrator_update(t, x, u, theta, dz):
    """dz = (x_e, y_e) unless the demand (u_b - u_1, r_b - u_2) is clipped."""
    integrate_unless_clipped(u[:5], u[5:7], theta[_S.limit_speed],
                             theta[_S.limit_turn_rate], dz)


@jitable
def _integrator_output(t, x, u, theta, y):
    y[0] = x[0]
    y[1] = x[1]


_INTEGRATOR = Kernel(_integrator_update, _integrator_output,
                     INTEGRATOR_LAYOUT.packing(None), feedthrough=False)


def position_integrator(limits=None, name="mrac_integrator"):
    """Create the integrator of the position errors, z' = (x_e, y_e).

    Parameters
    ----------
    limits : CommandLimits, optional
        The robot's limits: the integration stops while the demand
        :math:`(u_b - u_1, r_b - u_2)` of the law's output is beyond
        them. Default None (always integrates).
    name : str, optional
        Name of the block.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``x_e, y_e, psi_e, u_b, r_b, u[0], u[1]``, states and
        outputs ``z[0], z[1]`` (the output reads the state only).
    """
    return kernel_system(_INTEGRATOR, limit_params(limits), name=name,
                         inputs=_INPUTS, outputs=["z[0]", "z[1]"],
                         states=["z[0]", "z[1]"])


def integral_augmented_model(u_b, r_b, Q=None, R=None, Qi=None):
    """Return the LQI reference model (Am, Bm) and its gains at (u_b, r_b).

    Parameters
    ----------
    u_b, r_b : float
        Operating point (not both zero).
    Q, R, Qi : float or array_like, optional
        LQI weights, see `mrac_control.twr.lqi_gains` (defaults those
        of ``'lqi'``).

    Returns
    -------
    Am : ndarray, (5, 5)
    Bm : ndarray, (5, 2)
    K : ndarray, (2, 5)
        The ideal feedback gain [K Ki], with Am = A_aug - Bm K.
    """
    plant = linearized_plant(u_b, r_b)
    K, Ki = lqi_gains(u_b, r_b, Q, R, Qi)
    A = np.block([[np.asarray(plant.A), np.zeros((3, 2))],
                  [INTEGRATED, np.zeros((2, 2))]])
    Bm = np.vstack([np.asarray(plant.B), np.zeros((2, 2))])
    gain = np.hstack([K, Ki])
    return A - Bm @ gain, Bm, gain


def integral_design_weights(limits=None):
    r"""Return the LQI weights (Q, R, Qi) of `mrac_integral_controller`.

    Bryson's rule: each error and input weighted by the inverse square
    of its largest acceptable value, :math:`Q = Q_i = I /` `ERROR_SCALE`
    :sup:`2` and :math:`R = \operatorname{diag}(1/\bar u^2, 1/\bar r^2)`
    with :math:`\bar u = \min(u_{max}, \omega_d e)`, :math:`\bar r =
    \min(r_{max}, \omega_d e)`, e = `ERROR_SCALE` and :math:`\omega_d`
    the drive's full-scale bandwidth ``limits.bandwidth`` (its
    acceleration over its speed limit; without limits R = I: 1 m/s and
    1 rad/s). A channel's fastest pole is about :math:`\bar u / e`
    (:math:`\bar r / e`): a design from the limits alone puts the turn
    channel at :math:`r_{max} / e`, 50 rad/s on a robot turning up to
    5 rad/s, and a correction that fast would need the whole turn-rate
    range within 1/50 s; a drive that cannot accelerate that hard lags
    it and the loop falls into a cycle between the turn limits. The
    bound keeps each correction within the drive's acceleration
    (for the turn channel too, as long as the robot's radius of gyration
    about z is at most half its track: its yaw acceleration is then at
    least 2 / b times its forward one).

    Parameters
    ----------
    limits : CommandLimits, optional
        The robot's limits (and acceleration, if known).

    Returns
    -------
    Q : ndarray, (3, 3)
    R : ndarray, (2, 2)
    Qi : ndarray, (2, 2)
    """
    Q = np.eye(3) / ERROR_SCALE ** 2
    if limits is None:
        R = np.eye(2)
    else:
        fastest = limits.bandwidth * ERROR_SCALE
        R = np.diag([1.0 / min(limits.speed, fastest) ** 2,
                     1.0 / min(limits.turn_rate, fastest) ** 2])
    return Q, R, np.eye(2) / ERROR_SCALE ** 2


def _shielded(refmodel, Bm):
    """The reference model that also reads the deficit du (Bm du)."""
    return ct.ss(refmodel.A, np.hstack([refmodel.B, Bm]), refmodel.C,
                 np.hstack([refmodel.D, np.zeros((5, 2))]),
                 name=refmodel.name,
                 inputs=[*refmodel.input_labels, *DEFICIT_OUTPUTS],
                 states=list(refmodel.state_labels),
                 outputs=list(refmodel.output_labels))


@register("mrac_integral")
def mrac_integral_controller(scenario, Q=None, R=None, Qi=None,
                             name="mrac"):
    """Return MRAC on the error augmented with its position integrals.

    The law reads ``x_e, y_e, psi_e, z[0], z[1]``; its reference model
    is the LQI closed loop of `integral_augmented_model` at the
    scenario's operating point, designed with `integral_design_weights`
    (so the gains start matched, K1(0) = [K Ki], K2(0) = I, r = 0); the
    Lyapunov weight is ``blkdiag(scenario.Q, Q_z)`` with :math:`Q_z` the
    mean of ``scenario.Q``'s position weights on each integral. The learning rates are the scenario's
    ``gamma_x`` on the augmented state (a scalar, or identity), and its
    ``law_options``.

    Parameters
    ----------
    scenario : Scenario
        The set-up (operating point, limits, Q, learning rate).
    Q, R, Qi : float or array_like, optional
        LQI weights of the design; default `integral_design_weights`
        (Bryson's rule with the scenario's limits).
    name : str, optional
        Name of the law block.

    Returns
    -------
    ControllerBlocks
        The law, the integrator and the reference model.
    """
    scenario = scenario.check()
    defaults = integral_design_weights(scenario.limits)
    Q, R, Qi = (default if value is None else value
                for value, default in zip((Q, R, Qi), defaults))
    Am, Bm, K = integral_augmented_model(*scenario.operating_point(), Q, R,
                                         Qi)
    Qs = np.asarray(scenario.Q, dtype=float)
    Qz = np.mean(np.diag(Qs)[:2]) * np.eye(2)
    Qa = np.block([[Qs, np.zeros((3, 2))], [np.zeros((2, 3)), Qz]])
    gamma = scenario.gamma_x
    gamma = None if gamma is None or np.ndim(gamma) else float(gamma)
    integrator = position_integrator(scenario.limits,
                                     name=f"{name}_integrator")
    K2_0 = np.eye(2)
    options = law_options(scenario)
    law = adaptive_law(
        Bm, lyapunov_matrix(Am, Qa), K1_0=K, K2_0=K2_0, gamma_x=gamma,
        name=name, inputs=with_adapt_input(
            list(ERROR_LABELS) + ["z[0]", "z[1]"]
            + [f"xm[{i}]" for i in range(5)] + ["r[0]", "r[1]"], options),
        **options)
    refmodel = reference_model(Am, Bm)
    if scenario.limits is not None and scenario.limits.shield:
        refmodel = _shielded(refmodel, Bm)
    W_0 = initial_state(law)[K.size + K2_0.size:]

    def state_of(run):
        xm0 = np.concatenate([np.asarray(run.xm0, dtype=float)[:3],
                              np.zeros(2)])
        return {integrator.name: np.zeros(2),
                name: np.concatenate([np.ravel(K), np.ravel(K2_0), W_0]),
                refmodel.name: xm0}

    return ControllerBlocks((law, integrator, refmodel), state_of(scenario),
                            state_of)
