"""An adaptive inner velocity loop: MRAC on the robot's velocity dynamics.

The velocities :math:`z = (v, \\omega)` of `dynamic_robot` obey, with
the force and moment :math:`w = (F, M)` the wheel torques make,

.. math::

    \\dot z = A z + B w, \\qquad
    A = -\\operatorname{diag}(d_v / m,\\ d_\\omega / I), \\qquad
    B = \\operatorname{diag}(1/m,\\ 1/I) = B_n \\Lambda,

where :math:`B_n` is the nominal robot's and :math:`\\Lambda =
\\operatorname{diag}(m_n / m,\\ I_n / I)` is unknown (positive): the
uncertainty of a payload. `velocity_mrac` is the package's generic MRAC
(`mrac_control.reference_model` and `mrac_control.adaptive_law` with B
= B_n) on these dynamics, with the reference model

.. math::

    \\dot z_m = -\\omega_c z_m + \\omega_c c, \\qquad c = (u_a, r_a),

and the law :math:`w = -K_1 z + K_2 c`, started at the gains that match
the nominal robot exactly, so that with the nominal m, I the velocities
follow the commands through :math:`\\omega_c / (s + \\omega_c)` and the
gains never move. Lyapunov's argument holds for any positive
:math:`\\Lambda` (Lavretsky & Wise 2013, sec. 9.2): with
:math:`V = e^T P e + \\operatorname{tr}(\\Delta\\Theta^T B_n^T B
\\Delta\\Theta) / \\gamma`, :math:`\\dot V = -e^T e`, so the
velocity error tends to zero on a heavier or lighter robot. The gains
tend to :math:`K_1^* = \\operatorname{diag}(m \\omega_c - d_v,\\ I
\\omega_c - d_\\omega)`, :math:`K_2^* = \\omega_c
\\operatorname{diag}(m, I)` only under persistent excitation; on
tracking commands they move far less (the error vanishes first).
"""

import control as ct
import numpy as np

from ...kernel.jit import jitable
from ..._validation import as_positive_scalar, check_system_keywords
from ...blocks.law import adaptive_law
from ...kernel.kernel import Kernel, kernel_system, with_param_prefix
from ...kernel.layout import Layout, real
from ...design.matching import ideal_gains
from ...blocks.refmodel import lyapunov_matrix, reference_model
from .dynamic import DynamicOptions, wheel_torques

__all__ = ["velocity_model", "velocity_mrac", "wrench_torques",
           "wrench_torques_output", "DEFAULT_VELOCITY_GAMMA",
           "WRENCH_LAYOUT"]

#: Default learning rate gamma of `velocity_mrac`, chosen on a 3x payload
#: at t = 10 s under Kanayama's controller: the largest position error
#: 15-20 s after the step is 2.5 cm at gamma = 200, 2e-6 m at 1000.
DEFAULT_VELOCITY_GAMMA = 1000.0


def velocity_model(options):
    """Return A and B of the velocity dynamics of a dynamic robot.

    Parameters
    ----------
    options : DynamicOptions
        The robot; its first (t = 0) mass and inertia are used.

    Returns
    -------
    A : ndarray, (2, 2)
        The state matrix of :math:`\\dot z = A z + B (F, M)`, z = (v,
        omega).
    B : ndarray, (2, 2)
        Its input matrix.
    """
    if not isinstance(options, DynamicOptions):
        raise TypeError(f"options: expected a DynamicOptions, got "
                        f"{type(options).__name__}")
    values = options.values()
    m, inertia = values["payload"][0, 1:]
    d_v, d_w = values["friction_v"], values["friction_w"]
    return (-np.diag([d_v / m, d_w / inertia]),
            np.diag([1.0 / m, 1.0 / inertia]))


#: The parameter vector of `wrench_torques`: R and b (m).
WRENCH_LAYOUT = Layout("wrench", real("wrench_radius"), real("wrench_track"))
_W = WRENCH_LAYOUT.slots


@jitable
def wrench_torques_output(t, x, u, theta, y):
    """Write (tau_R, tau_L) = R/2 (F +- 2 M / b) from u = (F, M)."""
    y[0], y[1] = wheel_torques(u[0], u[1], theta[_W.wrench_radius],
                               theta[_W.wrench_track])


_WRENCH = Kernel(None, wrench_torques_output, WRENCH_LAYOUT.packing(None))


def wrench_torques(wheel_radius, track_width, **kwargs):
    """Create the static block from force and moment to wheel torques.

    .. math::

        \\tau_{R,L} = \\tfrac{R}{2} (F \\pm 2 M / b)

    the inverse of :math:`F = (\\tau_R + \\tau_L) / R`, :math:`M =
    b (\\tau_R - \\tau_L) / (2 R)`.

    Parameters
    ----------
    wheel_radius, track_width : float
        R and b (m), > 0.
    **kwargs
        Passed on to `control.nlsys`; default name ``'wrench'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``F, M``; outputs ``tau_R, tau_L``.
    """
    check_system_keywords(kwargs, wrench_torques)
    params = {"wrench_radius": as_positive_scalar(wheel_radius,
                                                 "wheel_radius"),
              "wrench_track": as_positive_scalar(track_width, "track_width")}
    kwargs.setdefault("name", "wrench")
    kwargs.setdefault("inputs", ["F", "M"])
    kwargs.setdefault("outputs", ["tau_R", "tau_L"])
    return kernel_system(_WRENCH, params, **kwargs)


def velocity_mrac(nominal=None, bandwidth=20.0, gamma=None, *,
                  name="velocity_mrac"):
    """Create the adaptive inner velocity loop (see the module's law).

    The reference model, the adaptive law and the torque map, joined
    with `control.interconnect`. The law is `mrac_control.adaptive_law`
    in its ``'paper'`` form, :math:`\\dot K_1 = s z^T \\Gamma`,
    :math:`\\dot K_2 = -s c^T \\Gamma` with :math:`s = B_n^{-1} P e`,
    P from :math:`A_m^T P + P A_m = -I` and :math:`\\Gamma = \\gamma I`.
    Since :math:`B_n^{-1} = \\operatorname{diag}(m_n, I_n)`, each gain
    moves in proportion to its own size: one `gamma` serves robots of
    any mass.

    Parameters
    ----------
    nominal : DynamicOptions, optional
        The design model: its mass, inertia and friction give B_n and
        the initial (matching) gains. Default `DynamicOptions()`.
    bandwidth : float, optional
        The bandwidth omega_c (rad/s) of the reference model, > 0.
        Default 20.
    gamma : float, optional
        Learning rate, > 0. Default `DEFAULT_VELOCITY_GAMMA`.
    name : str, optional
        Name of the loop; its blocks are ``refmodel`` (states ``v_m,
        w_m``), ``law`` (states ``K1[j,i]``, ``K2[j,k]``) and
        ``wrench``.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``u_a, r_a, u_a_true, r_a_true`` (commands, then the
        measured velocities); outputs ``tau_R, tau_L``; the signals of
        `velocity_pi`, so either closes the cascade. The initial state
        of the law block (`mrac_control.initial_state`) is the matching
        gains of `nominal`.
    """
    nominal = DynamicOptions() if nominal is None else nominal
    A, B = velocity_model(nominal)
    wc = as_positive_scalar(bandwidth, "bandwidth")
    gamma = as_positive_scalar(DEFAULT_VELOCITY_GAMMA if gamma is None
                               else gamma, "gamma")
    Am, Bm = -wc * np.eye(2), wc * np.eye(2)
    gains = ideal_gains(A, B, Am, Bm)
    P = lyapunov_matrix(Am, np.eye(2))
    refmodel = reference_model(Am, Bm, name="refmodel",
                               inputs=["u_a", "r_a"], states=["v_m", "w_m"],
                               outputs=["v_m", "w_m"])
    law = adaptive_law(B, P, K1_0=gains.K1, K2_0=gains.K2, gamma_x=gamma,
                       gamma_r=gamma, name="law",
                       inputs=["u_a_true", "r_a_true", "v_m", "w_m",
                               "u_a", "r_a"], outputs=["F", "M"])
    # Its parameters must not collide with an outer law's (see
    # with_param_prefix): they are velocity_law_gain, velocity_gamma_x...
    law = with_param_prefix(law, "velocity_")
    wrench = wrench_torques(nominal.wheel_radius, nominal.track_width,
                            name="wrench")
    return ct.interconnect([refmodel, law, wrench],
                           inputs=["u_a", "r_a", "u_a_true", "r_a_true"],
                           outputs=["tau_R", "tau_L"], name=name)
