"""Posture error of robot A relative to robot B (paper eqs. 13-19)."""

import control as ct
import numpy as np

from ...kernel.jit import jitable
from ..._validation import as_sample_time, as_vector, check_system_keywords
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import NO_PARAMETERS, Layout, flag
from .kinematics import states_output

__all__ = ["body_frame_error", "posture_error", "error_dynamics",
           "linearized_plant", "twr_input_matrix", "wrap_angle",
           "body_frame", "wrapped", "posture_error_output",
           "error_dynamics_update", "POSTURE_ERROR_LAYOUT"]

#: The parameter vector of `posture_error`: whether psi_e is wrapped.
POSTURE_ERROR_LAYOUT = Layout("posture_error", flag("wrap"))
_P = POSTURE_ERROR_LAYOUT.slots
_static = POSTURE_ERROR_LAYOUT.static

#: Posture-error signal names, in state order (x_e, y_e, psi_e).
ERROR_LABELS = ["x_e", "y_e", "psi_e"]


@jitable
def wrapped(angle):
    """Return `angle` (a number or an array) wrapped to (-pi, pi]."""
    w = np.mod(angle + np.pi, 2 * np.pi) - np.pi
    return w + 2 * np.pi * (w == -np.pi)


@jitable
def body_frame(xa, ya, pa, xb, yb, pb):
    """Return (x_e, y_e, psi_e) of eq. 13 (numbers or arrays)."""
    c = np.cos(pa)
    s = np.sin(pa)
    dx = xb - xa
    dy = yb - ya
    return c * dx + s * dy, -s * dx + c * dy, pb - pa


@jitable
def heading_error(difference):
    """Return a heading difference (a number) wrapped to (-pi, pi].

    Exactly `difference` when it is already in (-pi, pi], so that
    wrapping changes nothing (not even the last bit) while the headings
    stay within half a turn of each other.
    """
    if -np.pi < difference <= np.pi:
        return difference
    return wrapped(difference)


@jitable
def posture_error_output(t, x, u, theta, y):
    """Write eq. 13 for u = (x_a, y_a, psi_a, x_b, y_b, psi_b).

    theta: `POSTURE_ERROR_LAYOUT`; psi_e is wrapped to (-pi, pi] when
    ``wrap``.
    """
    xe, ye, pe = body_frame(u[0], u[1], u[2], u[3], u[4], u[5])
    y[0] = xe
    y[1] = ye
    y[2] = heading_error(pe) if _static(theta, _P.wrap) else pe


@jitable
def error_dynamics_update(t, x, u, theta, dx):
    """Write eq. 15 for x = (x_e, y_e, psi_e), u = (u_a, r_a, u_b, r_b)."""
    dx[0] = u[1] * x[1] + u[2] * np.cos(x[2]) - u[0]
    dx[1] = -u[1] * x[0] + u[2] * np.sin(x[2])
    dx[2] = u[3] - u[1]


def wrap_angle(angle):
    """Wrap angles to the interval (-pi, pi].

    Parameters
    ----------
    angle : float or array_like
        Angles (rad).

    Returns
    -------
    ndarray
        The angles plus the multiple of 2 pi that brings them into
        (-pi, pi].
    """
    return wrapped(np.asarray(angle, dtype=float))


def body_frame_error(posture_a, posture_b):
    """Return the posture error of eq. 13 (array operations).

    Parameters
    ----------
    posture_a, posture_b : array_like, (3, ...)
        Postures (x, y, psi) of robot A and reference robot B.

    Returns
    -------
    ndarray, (3, ...)
        ``(x_e, y_e, psi_e)`` in robot A's body frame, with
        ``psi_e = psi_b - psi_a`` not wrapped.
    """
    return np.array(body_frame(*np.asarray(posture_a, dtype=float),
                               *np.asarray(posture_b, dtype=float)))


def posture_error(wrap=False, **kwargs):
    """Create the static body-frame posture-error block (eq. 13).

    .. math::

        \\begin{bmatrix} x_e \\\\ y_e \\\\ \\psi_e \\end{bmatrix} =
        \\begin{bmatrix} \\cos\\psi_a & \\sin\\psi_a & 0 \\\\
        -\\sin\\psi_a & \\cos\\psi_a & 0 \\\\ 0 & 0 & 1 \\end{bmatrix}
        \\begin{bmatrix} x_b - x_a \\\\ y_b - y_a \\\\ \\psi_b - \\psi_a
        \\end{bmatrix}

    Parameters
    ----------
    wrap : bool, optional
        Wrap psi_e to (-pi, pi]. Default False: the simulated robots'
        headings are continuous states, so their difference is already
        the right error. Wrap when a heading comes from outside (a
        robot, an IMU, odometry, ROS or a physics engine reports yaw in
        (-pi, pi], a waypoint heading is wrapped; :doc:`/paper_reading`):
        the wrapped psi_e then equals the difference of the continuous
        headings whenever they are less than half a turn apart, whatever
        multiple of 2 pi either heading carries, so no law, integrator
        or adaptive gain downstream sees a 2 pi jump. Inside (-pi, pi]
        the difference is passed on unchanged, bit for bit. The digital
        controller (`mrac_control.twr.sampled_loop`,
        `mrac_control.twr.TrackingController`) wraps.
    **kwargs
        Passed on to `control.nlsys`; default name ``'posture_error'``.

    Returns
    -------
    control.NonlinearIOSystem
        Static block with inputs ``x_a, y_a, psi_a, x_b, y_b, psi_b`` and
        outputs ``x_e, y_e, psi_e``.
    """
    check_system_keywords(kwargs, posture_error, refuse_dt=False)
    if not isinstance(wrap, bool):
        raise TypeError(f"wrap: expected a bool, got {type(wrap).__name__}")

    kwargs.setdefault("name", "posture_error")
    kwargs.setdefault("inputs", ["x_a", "y_a", "psi_a", "x_b", "y_b", "psi_b"])
    kwargs.setdefault("outputs", list(ERROR_LABELS))
    return kernel_system(_POSTURE_ERROR, {"wrap": wrap}, **kwargs)


_POSTURE_ERROR = Kernel(None, posture_error_output,
                        POSTURE_ERROR_LAYOUT.packing(None))


def error_dynamics(**kwargs):
    """Create the nonlinear posture-error dynamics (eq. 15).

    .. math::

        \\dot x_e &= r_a y_e + u_b \\cos\\psi_e - u_a \\\\
        \\dot y_e &= -r_a x_e + u_b \\sin\\psi_e \\\\
        \\dot \\psi_e &= r_b - r_a

    Parameters
    ----------
    **kwargs
        Passed on to `control.nlsys`; default name ``'error_dynamics'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``u_a, r_a, u_b, r_b``; states and outputs
        ``x_e, y_e, psi_e``.
    """
    check_system_keywords(kwargs, error_dynamics)
    kwargs.setdefault("name", "error_dynamics")
    kwargs.setdefault("inputs", ["u_a", "r_a", "u_b", "r_b"])
    kwargs.setdefault("states", list(ERROR_LABELS))
    kwargs.setdefault("outputs", list(ERROR_LABELS))
    return kernel_system(_ERROR_DYNAMICS, **kwargs)


_ERROR_DYNAMICS = Kernel(error_dynamics_update, states_output,
                         NO_PARAMETERS.packing(None), feedthrough=False)


def twr_input_matrix():
    """Return the input matrix B of eq. 19 (3 x 2).

    Returns
    -------
    ndarray, (3, 2)
        B = [[1, 0], [0, 0], [0, 1]].
    """
    return np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])


def linearized_plant(u_b, r_a, **kwargs):
    """Create the linearised posture-error plant (eq. 19).

    .. math::

        \\dot x = \\begin{bmatrix} 0 & r_a & 0 \\\\ -r_a & 0 & u_b \\\\
        0 & 0 & 0 \\end{bmatrix} x + \\begin{bmatrix} 1 & 0 \\\\ 0 & 0 \\\\
        0 & 1 \\end{bmatrix} u, \\qquad u = \\begin{bmatrix} u_b - u_a \\\\
        r_b - r_a \\end{bmatrix}

    (eqs. 18-19, valid for small psi_e). As in the paper, r_a is treated
    as a known parameter of A: the plant is linear parameter-varying and
    at a fixed (u_b, r_a) it is LTI. As a linearisation of eq. 15 in the
    inputs it is exact only at x_e = y_e = 0, since r_a also multiplies
    (y_e, -x_e). On the reference trajectory r_a = r_b.

    Parameters
    ----------
    u_b : float
        Linear velocity of the reference robot.
    r_a : float
        Angular velocity of robot A at the operating point.
    **kwargs
        Passed on to `control.ss`. Defaults: name ``'twr_plant'``,
        inputs ``u[0], u[1]``, states and outputs ``x[0], x[1], x[2]``
        (x = (x_e, y_e, psi_e)), the generic names of `adaptive_law`.
        ``dt=Ts`` (> 0) gives the exact zero-order-hold discretisation
        (`control.sample_system`).

    Returns
    -------
    control.StateSpace
        The plant at (u_b, r_a), C = I, D = 0.
    """
    check_system_keywords(kwargs, linearized_plant, refuse_dt=False)
    u_b, r_a = as_vector([u_b, r_a], "u_b, r_a", 2)
    A = np.array([[0.0, r_a, 0.0], [-r_a, 0.0, u_b], [0.0, 0.0, 0.0]])
    kwargs.setdefault("name", "twr_plant")
    kwargs.setdefault("inputs", ["u[0]", "u[1]"])
    kwargs.setdefault("states", [f"x[{i}]" for i in range(3)])
    kwargs.setdefault("outputs", list(kwargs["states"]))
    Ts = as_sample_time(kwargs.pop("dt", None), "dt")
    plant = ct.ss(A, twr_input_matrix(), np.eye(3), np.zeros((3, 2)), **kwargs)
    return plant if Ts is None else ct.sample_system(plant, Ts, name=plant.name)
