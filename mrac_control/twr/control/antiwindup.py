"""The saturation deficit of robot A's wheels, for saturation-aware MRAC.

When the wheels saturate, robot A moves with body velocities (u_s, r_s)
that differ from the commanded (u_a, r_a). In the coordinates of the
controller (eq. 19, u = (u_b - u_a, r_b - r_a)) the delivered input is
u + du with the deficit

.. math::

    du = (u_a - u_s,\\; r_a - r_s), \\qquad
    (u_s, r_s) = \\left(\\tfrac{R}{2}(\\omega_R + \\omega_L),\\;
    \\tfrac{R}{b}(\\omega_R - \\omega_L)\\right)

from the saturated wheel speeds. Karason & Annaswamy (1994) feed B du
into the reference model, :math:`\\dot x_m = A_m x_m + B_m r + B\\, du`:
the tracking error e = x - x_m then obeys the unsaturated error
equation, so the adaptive law stops integrating the part of the error
that the wheels cannot remove (no windup), and the reference model
follows what the robot can do.

References
----------
S. P. Karason and A. M. Annaswamy, "Adaptive control in the presence of
input constraints", IEEE Trans. Automatic Control 39(11):2325-2330, 1994.
"""

from ...kernel.jit import jitable
from ..._validation import as_positive_scalar, check_system_keywords
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import Layout, real
from ..models.wheels import body_pair

__all__ = ["saturation_deficit", "deficit_output", "DEFICIT_INPUTS",
           "DEFICIT_LAYOUT"]

#: Inputs of `saturation_deficit`: the command and the saturated wheels.
DEFICIT_INPUTS = ["u_a", "r_a", "w_R", "w_L"]
#: The parameter vector of `saturation_deficit`: R and b (m), > 0.
DEFICIT_LAYOUT = Layout("deficit",
                        real("wheel_radius", check=as_positive_scalar),
                        real("track_width", check=as_positive_scalar))
_D = DEFICIT_LAYOUT.slots


@jitable
def deficit_output(t, x, u, theta, y):
    """Write du = (u_a - u_s, r_a - r_s); theta: `DEFICIT_LAYOUT`."""
    u_s, r_s = body_pair(u[2], u[3], theta[_D.wheel_radius],
                         theta[_D.track_width])
    y[0] = u[0] - u_s
    y[1] = u[1] - r_s


def saturation_deficit(wheel_radius, track_width, **kwargs):
    """Create the static block of the wheels' saturation deficit.

    Parameters
    ----------
    wheel_radius, track_width : float
        R and b of robot A (m), > 0; parameters of the block.
    **kwargs
        Passed on to `control.nlsys`; default name ``'deficit'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``u_a, r_a, w_R, w_L``; outputs ``du[0], du[1]``.
    """
    check_system_keywords(kwargs, saturation_deficit, refuse_dt=False)
    params = {"wheel_radius": as_positive_scalar(wheel_radius, "wheel_radius"),
              "track_width": as_positive_scalar(track_width, "track_width")}
    kwargs.setdefault("name", "deficit")
    kwargs.setdefault("inputs", list(DEFICIT_INPUTS))
    kwargs.setdefault("outputs", ["du[0]", "du[1]"])
    return kernel_system(Kernel(None, deficit_output,
                                DEFICIT_LAYOUT.packing(None)),
                         params, **kwargs)
