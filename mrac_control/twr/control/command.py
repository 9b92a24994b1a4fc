"""Conversion of the controller output into robot A's velocity commands."""

from ...kernel.jit import jitable
from ..._validation import check_system_keywords
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import NO_PARAMETERS

__all__ = ["velocity_command", "command_output", "COMMAND"]


@jitable
def command_output(t, x, u, theta, y):
    """Write (u_a, r_a) = (u_b - u_1, r_b - u_2) from (u_b, r_b, u_1, u_2)."""
    y[0] = u[0] - u[2]
    y[1] = u[1] - u[3]


#: The command block's equation.
COMMAND = Kernel(None, command_output, NO_PARAMETERS.packing(None))


def velocity_command(**kwargs):
    """Create the block commanding robot A from u = (u_1, u_2).

    .. math::

        u_a = u_b - u_1, \\qquad r_a = r_b - u_2

    the inverse of the input definition of eq. 19.

    Parameters
    ----------
    **kwargs
        Passed on to `control.nlsys`; default name ``'command'``.

    Returns
    -------
    control.NonlinearIOSystem
        Static block with inputs ``u_b, r_b, u[0], u[1]`` and outputs
        ``u_a, r_a``.
    """
    check_system_keywords(kwargs, velocity_command, refuse_dt=False)
    kwargs.setdefault("name", "command")
    kwargs.setdefault("inputs", ["u_b", "r_b", "u[0]", "u[1]"])
    kwargs.setdefault("outputs", ["u_a", "r_a"])
    return kernel_system(COMMAND, **kwargs)
