"""A torque-driven differential-drive robot and its inner velocity loop.

The dynamic model of Fierro & Lewis (1997) and Fukao, Nakagawa & Adachi
(2000) with the centre of mass on the wheel axle: mass m, yaw inertia
I, wheel radius R, track width b, viscous friction d_v, d_w, driven by
the wheel torques,

.. math::

    \\dot x = v \\cos\\psi, \\quad \\dot y = v \\sin\\psi, \\quad
    \\dot\\psi = \\omega, \\qquad
    m \\dot v = \\frac{\\tau_R + \\tau_L}{R} - d_v v, \\quad
    I \\dot\\omega = \\frac{b}{2R}(\\tau_R - \\tau_L) - d_\\omega \\omega,

with the torques clipped to ``|tau| <= max_torque`` when a limit is
given. Mass and inertia may change at given times (a payload picked
up). Three modelling facts to know when comparing with the literature:

- ``track_width`` b is the full distance between the wheels; Fukao et
  al. write the model with half of it (their b is our b / 2, hence the
  b / (2R) above where they have b / R);
- the wheels have no spin inertia: a wheel of spin inertia I_w about
  its axle acts as a larger body, :math:`m + 2 I_w / R^2` and
  :math:`I + I_w b^2 / (2 R^2)` (pass those as ``mass`` and
  ``inertia``);
- the friction d_v, d_w acts on the body speeds v and omega, not on
  each wheel's speed (a wheel friction d per wheel is
  :math:`d_v = 2 d / R^2`, :math:`d_\\omega = d b^2 / (2 R^2)`).
 `velocity_pi` is a fixed-gain inner loop that turns the kinematic
controller's velocity commands ``u_a, r_a`` into torques, designed for
the nominal m, I; `pi_robot_a` joins the two into one block with the
kinematic robot's inputs and outputs (`mrac_control.twr.dynamic_robot_a`
builds it, or the adaptive inner loop), so that the tracking loop
becomes a cascade: kinematic controller -> velocity loop -> torques.
"""

from dataclasses import dataclass

import numpy as np

from ...kernel.jit import jitable
from ..._validation import as_positive_scalar, check_system_keywords
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import Layout, array, inner, matrix, nested, real, size
from .kinematics import unicycle_rates
from .wheels import wheel_pair

__all__ = ["DynamicOptions", "dynamic_robot", "velocity_pi",
           "pi_robot_a", "dynamic_update", "dynamic_output", "DYNAMIC_EXTRA_OUTPUTS",
           "velocity_pi_output", "velocity_pi_update", "wheel_torques", "cascade_update",
           "cascade_output", "DYNAMIC_LAYOUT", "VELOCITY_PI_LAYOUT",
           "CASCADE_LAYOUT"]

#: The parameter vector of `dynamic_robot`: R, b, the frictions d_v, d_w,
#: the torque limit (0: none) and the payload table, one row (t_start,
#: m, I) per segment, the first at t = 0.
DYNAMIC_LAYOUT = Layout(
    "dynamic", real("wheel_radius"), real("track_width"), real("friction_v"),
    real("friction_w"), real("max_torque"), size("rows", static=False),
    array("payload", "rows", 3))
_D = DYNAMIC_LAYOUT.slots


@dataclass(frozen=True)
class DynamicOptions:
    """Parameters of the dynamic robot, checked at creation.

    Parameters
    ----------
    mass : float
        Mass m (kg), > 0. Default 10.
    inertia : float
        Yaw inertia I (kg m^2), > 0. Default 0.5.
    wheel_radius, track_width : float
        R and b (m), > 0. Defaults 0.1 and 0.4. b is the full distance
        between the wheels (Fukao et al.'s b is half of it).
    friction_v, friction_w : float
        Viscous friction d_v (N s/m) and d_w (N m s), >= 0, on the body
        speeds v and omega. Default 0.
    max_torque : float or None
        Wheel-torque limit (N m), > 0; None (default) for none.
    payload : sequence of (float, float, float)
        ``(time, mass, inertia)`` changes, times strictly increasing
        and > 0. Default () (constant).

    Notes
    -----
    The wheels have no spin inertia: a robot whose wheels have the spin
    inertia I_w is this model with mass :math:`m + 2 I_w / R^2` and
    inertia :math:`I + I_w b^2 / (2 R^2)`.
    """

    mass: float = 10.0
    inertia: float = 0.5
    wheel_radius: float = 0.1
    track_width: float = 0.4
    friction_v: float = 0.0
    friction_w: float = 0.0
    max_torque: object = None
    payload: tuple = ()

    def __post_init__(self):
        self.values()

    def values(self):
        """Return the checked parameters, named as in `DYNAMIC_LAYOUT`.

        Returns
        -------
        dict
            ``wheel_radius, track_width, friction_v, friction_w``,
            ``max_torque`` (0: none) and ``payload``, an array of rows
            (t_start, m, I), the first at t = 0.
        """
        m = as_positive_scalar(self.mass, "mass")
        inertia = as_positive_scalar(self.inertia, "inertia")
        R = as_positive_scalar(self.wheel_radius, "wheel_radius")
        b = as_positive_scalar(self.track_width, "track_width")
        d_v = as_positive_scalar(self.friction_v, "friction_v", allow_zero=True)
        d_w = as_positive_scalar(self.friction_w, "friction_w", allow_zero=True)
        limit = (0.0 if self.max_torque is None
                 else as_positive_scalar(self.max_torque, "max_torque"))
        rows, last = [(0.0, m, inertia)], 0.0
        for i, entry in enumerate(self.payload):
            if not (isinstance(entry, (tuple, list)) and len(entry) == 3):
                raise TypeError(f"payload[{i}]: expected (time, mass, "
                                f"inertia), got {entry!r}")
            t = as_positive_scalar(entry[0], f"payload[{i}]")
            if t <= last:
                raise ValueError(f"payload[{i}]: times must increase "
                                 f"strictly; got {t:g} after {last:g}")
            rows.append((t, as_positive_scalar(entry[1], f"payload[{i}]"),
                         as_positive_scalar(entry[2], f"payload[{i}]")))
            last = t
        return dict(wheel_radius=R, track_width=b, friction_v=d_v,
                    friction_w=d_w, max_torque=limit,
                    payload=np.array(rows, dtype=float))


@jitable
def wheel_torques(force, moment, R, b):
    """Return (tau_R, tau_L) = R/2 (F +- 2 M / b), unchecked.

    The inverse of :math:`F = (\\tau_R + \\tau_L) / R`, :math:`M =
    b (\\tau_R - \\tau_L) / (2 R)` of `dynamic_update`.

    Parameters
    ----------
    force, moment : float
        F (N) and M (N m) on the body.
    R, b : float
        Wheel radius and track width (m).

    Returns
    -------
    tau_R, tau_L : float
        Wheel torques (N m).
    """
    return (0.5 * R * (force + 2.0 * moment / b),
            0.5 * R * (force - 2.0 * moment / b))


@jitable
def _torques(u, theta):
    limit = theta[_D.max_torque]
    tau_R = u[0]
    tau_L = u[1]
    if limit > 0.0:
        tau_R = min(max(tau_R, -limit), limit)
        tau_L = min(max(tau_L, -limit), limit)
    return tau_R, tau_L


@jitable
def dynamic_update(t, x, u, theta, dx):
    """Write the derivative of (x, y, psi, v, omega) under torques u."""
    R = theta[_D.wheel_radius]
    b = theta[_D.track_width]
    count = int(theta[_D.rows])
    payload = matrix(theta, _D.payload, count, 3)
    row = 0
    for k in range(1, count):
        if t >= payload[k, 0]:
            row = k
    mass, inertia = payload[row, 1], payload[row, 2]
    tau_R, tau_L = _torques(u, theta)
    unicycle_rates(x[3], x[4], x[2], dx)
    dx[3] = ((tau_R + tau_L) / R - theta[_D.friction_v] * x[3]) / mass
    dx[4] = (b / (2.0 * R) * (tau_R - tau_L)
             - theta[_D.friction_w] * x[4]) / inertia


@jitable
def dynamic_output(t, x, u, theta, y):
    """Write the posture, velocities, wheel speeds and applied torques."""
    for i in range(5):
        y[i] = x[i]
    y[5], y[6] = wheel_pair(x[3], x[4], theta[_D.wheel_radius],
                            theta[_D.track_width])
    tau_R, tau_L = _torques(u, theta)
    y[7] = tau_R
    y[8] = tau_L


#: Outputs of `dynamic_robot` after the states.
DYNAMIC_EXTRA_OUTPUTS = ["w_R", "w_L", "tau_R_applied", "tau_L_applied"]

def _dynamic_values(params, horizon):
    return params["dynamic"].values()


_DYNAMIC = Kernel(dynamic_update, dynamic_output,
                  DYNAMIC_LAYOUT.packing(_dynamic_values), feedthrough=(7, 8))


def dynamic_robot(options=None, **kwargs):
    """Create the torque-driven robot (see the module's equations).

    Parameters
    ----------
    options : DynamicOptions, optional
        Default `DynamicOptions()`.
    **kwargs
        Passed on to `control.nlsys`; default name ``'dynamic'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``tau_R, tau_L``; states and first outputs ``x_a_true,
        y_a_true, psi_a_true, u_a_true, r_a_true``; then the wheel
        speeds ``w_R, w_L`` = (v +- b omega / 2) / R and the applied
        torques ``tau_R_applied, tau_L_applied``. ``params['dynamic']``
        holds the options.
    """
    check_system_keywords(kwargs, dynamic_robot)
    options = DynamicOptions() if options is None else options
    if not isinstance(options, DynamicOptions):
        raise TypeError(f"options: expected a DynamicOptions, got "
                        f"{type(options).__name__}")
    states = ["x_a_true", "y_a_true", "psi_a_true", "u_a_true", "r_a_true"]
    kwargs.setdefault("name", "dynamic")
    kwargs.setdefault("inputs", ["tau_R", "tau_L"])
    kwargs.setdefault("outputs", states + DYNAMIC_EXTRA_OUTPUTS)
    return kernel_system(_DYNAMIC, {"dynamic": options}, states=states,
                         **kwargs)


#: The parameter vector of `velocity_pi`: the nominal robot's R, b, m,
#: I, d_v, d_w (its first mass and inertia) and the bandwidth omega_c.
VELOCITY_PI_LAYOUT = Layout(
    "velocity_pi", real("wheel_radius"), real("track_width"), real("mass"),
    real("inertia"), real("friction_v"), real("friction_w"),
    real("bandwidth"))
_P = VELOCITY_PI_LAYOUT.slots


@jitable
def velocity_pi_update(t, x, u, theta, dz):
    """Integrate the velocity errors; u = (u_a, r_a, v, omega)."""
    dz[0] = u[0] - u[2]
    dz[1] = u[1] - u[3]


@jitable
def velocity_pi_output(t, x, u, theta, y):
    """Write the wheel torques of the PI law; theta: `VELOCITY_PI_LAYOUT`."""
    R = theta[_P.wheel_radius]
    b = theta[_P.track_width]
    wc = theta[_P.bandwidth]
    force = theta[_P.mass] * (2.0 * wc * (u[0] - u[2]) + wc * wc * x[0]) \
        + theta[_P.friction_v] * u[2]
    moment = theta[_P.inertia] * (2.0 * wc * (u[1] - u[3]) + wc * wc * x[1]) \
        + theta[_P.friction_w] * u[3]
    y[0], y[1] = wheel_torques(force, moment, R, b)


def _pi_values(params, horizon):
    nominal = params["pi_nominal"].values()
    mass, inertia = nominal["payload"][0, 1:]
    return dict(wheel_radius=nominal["wheel_radius"],
                track_width=nominal["track_width"], mass=mass,
                inertia=inertia, friction_v=nominal["friction_v"],
                friction_w=nominal["friction_w"],
                bandwidth=as_positive_scalar(params["pi_bandwidth"],
                                             "bandwidth"))


_PI = Kernel(velocity_pi_update, velocity_pi_output,
             VELOCITY_PI_LAYOUT.packing(_pi_values))


def velocity_pi(nominal=None, bandwidth=20.0, **kwargs):
    """Create the inner PI velocity loop designed for nominal m, I.

    .. math::

        F &= m_n (2\\omega_c e_v + \\omega_c^2 \\textstyle\\int e_v)
             + d_{v,n} v, \\qquad
        M = I_n (2\\omega_c e_\\omega + \\omega_c^2
             \\textstyle\\int e_\\omega) + d_{\\omega,n} \\omega \\\\
        \\tau_{R,L} &= \\tfrac{R}{2}(F \\pm 2 M / b)

    with :math:`e_v = u_a - v`, :math:`e_\\omega = r_a - \\omega`: with
    the nominal m, I each velocity follows its command through
    :math:`(2\\omega_c s + \\omega_c^2)/(s + \\omega_c)^2`.

    Parameters
    ----------
    nominal : DynamicOptions, optional
        The robot the loop is designed for (its first mass, inertia).
    bandwidth : float, optional
        Bandwidth omega_c (rad/s), > 0. Default 20.
    **kwargs
        Passed on to `control.nlsys`; default name ``'velocity_pi'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``u_a, r_a, u_a_true, r_a_true``; states ``z_v, z_w``;
        outputs ``tau_R, tau_L``.
    """
    check_system_keywords(kwargs, velocity_pi)
    nominal = DynamicOptions() if nominal is None else nominal
    if not isinstance(nominal, DynamicOptions):
        raise TypeError(f"nominal: expected a DynamicOptions, got "
                        f"{type(nominal).__name__}")
    bandwidth = as_positive_scalar(bandwidth, "bandwidth")
    kwargs.setdefault("name", "velocity_pi")
    kwargs.setdefault("inputs", ["u_a", "r_a", "u_a_true", "r_a_true"])
    kwargs.setdefault("outputs", ["tau_R", "tau_L"])
    return kernel_system(_PI, {"pi_nominal": nominal,
                               "pi_bandwidth": bandwidth},
                         states=["z_v", "z_w"], **kwargs)


#: The parameter vector of `pi_robot_a`: the robot's and the PI's.
CASCADE_LAYOUT = Layout("cascade", nested("dynamic", DYNAMIC_LAYOUT),
                        nested("pi", VELOCITY_PI_LAYOUT))
_C = CASCADE_LAYOUT.slots


@jitable
def _cascade_torques(x, u, theta, tau):
    """Write the PI torques of state x, command u; return the PI's input."""
    vel = np.empty(4)
    vel[0] = u[0]
    vel[1] = u[1]
    vel[2] = x[3]
    vel[3] = x[4]
    velocity_pi_output(0.0, x[5:], vel, inner(theta, _C.pi), tau)
    return vel


@jitable
def cascade_update(t, x, u, theta, dx):
    """Write the derivative of the robot's and the PI's states."""
    tau = np.empty(2)
    vel = _cascade_torques(x, u, theta, tau)
    dynamic_update(t, x, tau, inner(theta, _C.dynamic), dx)
    velocity_pi_update(t, x[5:], vel, inner(theta, _C.pi), dx[5:])


@jitable
def cascade_output(t, x, u, theta, y):
    """Write the posture, velocities, wheel speeds and applied torques."""
    tau = np.empty(2)
    _cascade_torques(x, u, theta, tau)
    dynamic_output(t, x, tau, inner(theta, _C.dynamic), y)


def _cascade_values(params, horizon):
    return dict(dynamic=params["dynamic"].values(),
                pi=_pi_values(params, horizon))


#: The posture and velocities are states; only the torques read u.
_CASCADE = Kernel(cascade_update, cascade_output,
                  CASCADE_LAYOUT.packing(_cascade_values), feedthrough=(7, 8))


def pi_robot_a(options, nominal, bandwidth, name="robot_a"):
    """Return robot A as the cascade velocity PI -> dynamic robot.

    One kernel: `dynamic_update` driven by `velocity_pi_output`, so that
    the fast paths see that the posture does not read the command. Use
    `mrac_control.twr.dynamic_robot_a`, which checks its arguments.

    Parameters
    ----------
    options, nominal : DynamicOptions
        The true robot and the PI loop's design model.
    bandwidth : float
        Bandwidth omega_c (rad/s) of `velocity_pi`, > 0.
    name : str, optional
        Default ``'robot_a'``.

    Returns
    -------
    control.NonlinearIOSystem
        States ``x_a_true, y_a_true, psi_a_true, u_a_true, r_a_true,
        z_v, z_w``.
    """
    params = {"dynamic": options, "pi_nominal": nominal,
              "pi_bandwidth": as_positive_scalar(bandwidth, "bandwidth")}
    return kernel_system(
        _CASCADE, params, name=name, inputs=["u_a", "r_a"],
        states=["x_a_true", "y_a_true", "psi_a_true", "u_a_true", "r_a_true",
                "z_v", "z_w"],
        outputs=["x_a", "y_a", "psi_a", "u_a_true", "r_a_true",
                 *DYNAMIC_EXTRA_OUTPUTS])
