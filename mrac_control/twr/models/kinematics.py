"""Unicycle kinematics of a two-wheeled robot (paper eqs. 3-8)."""

import math

from ...kernel.jit import jitable
from ..._validation import check_system_keywords
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import NO_PARAMETERS

__all__ = ["unicycle", "unicycle_rates", "unicycle_update", "states_output",
           "UNICYCLE"]


@jitable
def unicycle_rates(speed, turn_rate, heading, dx):
    """Write (u cos psi, u sin psi, r), eqs. 3-8, into dx[0:3] (all robots)."""
    dx[0] = speed * math.cos(heading)
    dx[1] = speed * math.sin(heading)
    dx[2] = turn_rate


@jitable
def unicycle_update(t, x, u, theta, dx):
    """Write `unicycle_rates` for x = (x, y, psi), u = (u, r)."""
    unicycle_rates(u[0], u[1], x[2], dx)


@jitable
def states_output(t, x, u, theta, y):
    """Write y = x (a block whose outputs are its states)."""
    for i in range(y.size):
        y[i] = x[i]


#: The unicycle's equations (eqs. 3-8).
UNICYCLE = Kernel(unicycle_update, states_output,
                  NO_PARAMETERS.packing(None), feedthrough=False)


def unicycle(robot="a", **kwargs):
    """Create the planar kinematics of a two-wheeled robot.

    .. math::

        \\dot x = u \\cos\\psi, \\quad \\dot y = u \\sin\\psi, \\quad
        \\dot\\psi = r

    (paper eqs. 3-5 for robot A, 6-8 for robot B). The linear velocity u
    and the angular velocity r are inputs: the robot follows its
    commands at once (:doc:`/paper_reading`).

    Parameters
    ----------
    robot : str, optional
        Suffix of the signal names: robot ``'a'`` (default) has inputs
        ``u_a, r_a`` and states and outputs ``x_a, y_a, psi_a``; robot
        ``'b'`` the same with ``_b``.
    **kwargs
        Passed on to `control.nlsys`; the default name is
        ``'robot_<robot>'``.

    Returns
    -------
    control.NonlinearIOSystem
        The robot; headings are continuous (not wrapped) angles.
    """
    check_system_keywords(kwargs, unicycle)
    if not isinstance(robot, str) or not robot.isidentifier():
        raise ValueError(f"robot: expected a short identifier such as 'a', "
                         f"got {robot!r}")
    kwargs.setdefault("name", f"robot_{robot}")
    kwargs.setdefault("inputs", [f"u_{robot}", f"r_{robot}"])
    kwargs.setdefault("states", [f"x_{robot}", f"y_{robot}", f"psi_{robot}"])
    kwargs.setdefault("outputs", list(kwargs["states"]))
    return kernel_system(UNICYCLE, **kwargs)
