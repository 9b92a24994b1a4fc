"""A robot's command limits as a design input of its controllers.

A real robot bounds what it can be asked to do: Clearpath's Husky takes
at most 1.0 m/s and 2.0 rad/s. `CommandLimits` carries those bounds in
a `Scenario` (field ``limits``); with them, every controller of
`mrac_control.twr.CONTROLLERS` is built to respect them:

- the command block clips :math:`(u_a, r_a)` to the limits
  (`limited_command`) and outputs the deficit
  :math:`du = (u_a^{raw} - u_a, r_a^{raw} - r_a)`, the part of the
  command the robot is not given;
- the integral laws (``'lqi'``, ``'kanayama_i'``) stop integrating
  while their command is clipped (conditional integration,
  `windup_gate`); behind an inner velocity loop they see only the
  clipping of their own demand, not the inner loop's (which asks the
  robot for more than the demand when it turns less than asked);
- an inner velocity loop clips its own command and does not wind up
  (see `mrac_control.twr.control.inner_loop`);
- with ``hold_gains=True``, every MRAC law holds its gains while its
  demand is clipped (`mrac_control.twr.control.adaptation_gate`), the
  adaptive laws' conditional integration;
- with ``shield=True``, every MRAC law's reference model reads the
  deficit through B of eq. 19, :math:`\\dot x_m = A_m x_m + B_m r +
  B\\, du` (Karason & Annaswamy 1994, `shield_reference_model`): the
  error e = x - x_m then obeys the unsaturated error equation, so the
  gains do not adapt to what the robot cannot do -- provided the robot
  delivers the clipped command. It is off by default: on the Bullet
  Husky, which turns at 15-60 % of the command, the deficit the model
  is given is far less than the real one, and the matched MRAC laws
  built with it diverge (see the physics-engine guide).

With u = (u_b - u_a, r_b - r_a) (eq. 19) the input the robot receives
is :math:`u_b - \\operatorname{sat}(u_a^{raw}) = u + du`, which is why
B du is the term the reference model needs.

References
----------
S. P. Karason and A. M. Annaswamy, "Adaptive control in the presence of
input constraints", IEEE Trans. Automatic Control 39(11):2325-2330, 1994.
"""

import dataclasses
import math

import control as ct
import numpy as np

from ...kernel.jit import jitable
from ..._validation import as_positive_scalar, check_system_keywords
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import Layout, real
from .posture import twr_input_matrix

__all__ = ["CommandLimits", "HUSKY_LIMITS", "limited_command",
           "limited_command_output", "windup_gate", "clip_pair", "limited",
           "shield_reference_model", "limit_params", "DEFICIT_OUTPUTS",
           "LIMIT_FIELDS", "LIMITS_LAYOUT", "SATURATION_LAYER",
           "inside_limit"]

#: Outputs of `limited_command` after the clipped commands.
DEFICIT_OUTPUTS = ["du[0]", "du[1]"]


@dataclasses.dataclass(frozen=True)
class CommandLimits:
    """Bounds on robot A's commanded body velocities.

    Parameters
    ----------
    speed : float
        Largest forward speed :math:`|u_a|` (m/s), > 0.
    turn_rate : float
        Largest turn rate :math:`|r_a|` (rad/s), > 0.
    shield : bool
        Shield every MRAC law's reference model from the clipping
        (`shield_reference_model`). Default False.
    acceleration : float or None
        Largest forward acceleration the drive can give (m/s^2), > 0, or
        None (default: unknown). ``acceleration / speed`` is the drive's
        full-scale bandwidth, the inverse of the time it takes from rest
        to the speed limit; designs built from the limits
        (``'mrac_integral'``) keep their bandwidth below it.
        `mrac_control.twr.physics.simulate_physics` fills it from the
        robot's motors (`DriveGeometry.max_acceleration`).
    hold_gains : bool or 'outward'
        True: hold every MRAC law's gains while its demand is clipped
        (`mrac_control.twr.control.adaptation_gate`), as the integral
        laws hold their integrators. ``'outward'``: hold only the gains
        of a clipped channel, and only against pushing its demand
        further beyond the limit (conditional adaptation). Default
        False.

    Raises
    ------
    ValueError, TypeError
        If a limit is not a finite number > 0, `shield` not a bool or
        `hold_gains` not a bool or ``'outward'`` (the message names it).

    Examples
    --------
    >>> from mrac_control import twr
    >>> twr.CommandLimits(speed=1.0, turn_rate=2.0).as_array().tolist()
    [1.0, 2.0]
    """

    speed: float
    turn_rate: float
    shield: bool = False
    acceleration: float = None
    hold_gains: object = False

    def __post_init__(self):
        if not isinstance(self.shield, bool):
            raise TypeError(f"shield: expected a bool, got "
                            f"{type(self.shield).__name__}")
        if not (isinstance(self.hold_gains, bool) or (
                isinstance(self.hold_gains, str)
                and self.hold_gains == "outward")):
            raise TypeError(f"hold_gains: expected a bool or 'outward', "
                            f"got {self.hold_gains!r}")
        object.__setattr__(self, "speed",
                           as_positive_scalar(self.speed, "speed"))
        object.__setattr__(self, "turn_rate",
                           as_positive_scalar(self.turn_rate, "turn_rate"))
        if self.acceleration is not None:
            object.__setattr__(self, "acceleration", as_positive_scalar(
                self.acceleration, "acceleration"))

    @property
    def bandwidth(self):
        """The drive's full-scale bandwidth ``acceleration / speed`` (1/s).

        Returns
        -------
        float
            ``inf`` when the acceleration is unknown.
        """
        if self.acceleration is None:
            return math.inf
        return self.acceleration / self.speed

    def as_array(self):
        """Return the limits as one array.

        Returns
        -------
        ndarray, (2,)
            ``[speed, turn_rate]``.
        """
        return np.array([self.speed, self.turn_rate])

    def exceeded(self, u, r):
        """Return True where a command (u, r) is beyond a limit.

        Parameters
        ----------
        u, r : array_like
            Commanded speeds (m/s) and turn rates (rad/s).

        Returns
        -------
        ndarray of bool
            True where ``|u| > speed`` or ``|r| > turn_rate``.
        """
        return ((np.abs(np.asarray(u, float)) > self.speed)
                | (np.abs(np.asarray(r, float)) > self.turn_rate))


#: Clearpath's published limits of the Husky.
HUSKY_LIMITS = CommandLimits(speed=1.0, turn_rate=2.0)


def as_limits(limits, name="limits"):
    """Return `limits` as CommandLimits or None, or raise naming `name`."""
    if limits is None or isinstance(limits, CommandLimits):
        return limits
    raise TypeError(f"{name}: expected a CommandLimits or None, got "
                    f"{type(limits).__name__}")


def limit_params(limits):
    """Return the parameters a limit-aware block reads.

    Parameters
    ----------
    limits : CommandLimits or None

    Returns
    -------
    dict
        ``limit_speed`` and ``limit_turn_rate`` (0 for no limit).
    """
    limits = as_limits(limits)
    if limits is None:
        return {"limit_speed": 0.0, "limit_turn_rate": 0.0}
    return {"limit_speed": limits.speed, "limit_turn_rate": limits.turn_rate}


def _limit(value, name):
    return as_positive_scalar(value, name, allow_zero=True)


#: The limits as fields of a kernel's `mrac_control.kernel.Layout`, named
#: as `limit_params`: ``limit_speed`` and ``limit_turn_rate``, finite and
#: >= 0 (0: no limit; both > 0: limited, see `limited`).
LIMIT_FIELDS = (real("limit_speed", 0.0, check=_limit),
                real("limit_turn_rate", 0.0, check=_limit))
#: The parameter vector of `limited_command`: the limits alone.
LIMITS_LAYOUT = Layout("limits", *LIMIT_FIELDS)
_L = LIMITS_LAYOUT.slots


@jitable
def limited(u_max, r_max):
    """True if both limits are set (> 0): the command is clipped."""
    return u_max > 0.0 and r_max > 0.0


@jitable
def clip_pair(u, r, u_max, r_max):
    """Return (u, r) clipped to [-u_max, u_max] x [-r_max, r_max]."""
    return min(max(u, -u_max), u_max), min(max(r, -r_max), r_max)


@jitable
def windup_gate(u, r, u_max, r_max):
    """Return 0.0 if the command (u, r) is beyond a limit, else 1.0.

    Without limits (`limited` false) the gate is always 1.
    """
    if not limited(u_max, r_max):
        return 1.0
    if abs(u) > u_max or abs(r) > r_max:
        return 0.0
    return 1.0


#: Width of the band beyond a limit, as a fraction of it, over which a
#: rule that holds up to the limit blends out (the adaptive inner loop's
#: clipped channel, `mrac_control.twr.control.adaptation_gate`): the
#: right-hand side stays continuous, so a variable-step solver does not
#: chatter on the limit (the boundary layer of a smooth projection).
SATURATION_LAYER = 0.05


@jitable
def inside_limit(ratio):
    """1 up to a limit (ratio = |value| / limit <= 1), 0 beyond 1 + layer.

    Linear across the layer `SATURATION_LAYER`.
    """
    if ratio <= 1.0:
        return 1.0
    if ratio >= 1.0 + SATURATION_LAYER:
        return 0.0
    return (1.0 + SATURATION_LAYER - ratio) / SATURATION_LAYER


@jitable
def limited_command_output(t, x, u, theta, y):
    """Write the clipped (u_a, r_a) and the deficit du.

    u = (u_b, r_b, u_1, u_2); theta: `LIMITS_LAYOUT`.
    """
    u_a = u[0] - u[2]
    r_a = u[1] - u[3]
    u_max, r_max = theta[_L.limit_speed], theta[_L.limit_turn_rate]
    if limited(u_max, r_max):
        u_c, r_c = clip_pair(u_a, r_a, u_max, r_max)
    else:
        u_c, r_c = u_a, r_a
    y[0] = u_c
    y[1] = r_c
    y[2] = u_a - u_c
    y[3] = r_a - r_c


_LIMITED_COMMAND = Kernel(None, limited_command_output,
                          LIMITS_LAYOUT.packing(None))


def limited_command(limits, outputs=("u_a", "r_a"), **kwargs):
    """Create the command block that respects robot A's limits.

    .. math::

        (u_a, r_a) = \\operatorname{sat}(u_b - u_1,\\ r_b - u_2), \\qquad
        du = (u_b - u_1, r_b - u_2) - (u_a, r_a)

    Parameters
    ----------
    limits : CommandLimits
        The bounds; the block's parameters ``limit_speed``,
        ``limit_turn_rate``.
    outputs : sequence of 2 str, optional
        Names of the clipped commands; default ``('u_a', 'r_a')``
        (``('u_d', 'r_d')`` when an inner velocity loop follows).
    **kwargs
        Passed on to `control.nlsys`; default name ``'command'``.

    Returns
    -------
    control.NonlinearIOSystem
        Static block with inputs ``u_b, r_b, u[0], u[1]`` and outputs
        `outputs` and ``du[0], du[1]``.
    """
    check_system_keywords(kwargs, limited_command, refuse_dt=False)
    if not isinstance(limits, CommandLimits):
        raise TypeError(f"limits: expected a CommandLimits, got "
                        f"{type(limits).__name__}")
    kwargs.setdefault("name", "command")
    kwargs.setdefault("inputs", ["u_b", "r_b", "u[0]", "u[1]"])
    return kernel_system(_LIMITED_COMMAND, limit_params(limits),
                         outputs=[*outputs, *DEFICIT_OUTPUTS], **kwargs)


def shield_reference_model(refmodel):
    """Return a reference model that also reads the deficit du.

    :math:`\\dot x_m = A_m x_m + B_m r + B\\, du` with B of eq. 19:
    the same state, outputs and name as `refmodel`, two more inputs
    ``du[0], du[1]``.

    Parameters
    ----------
    refmodel : control.StateSpace
        A continuous reference model of the posture error (3 states).

    Returns
    -------
    control.StateSpace
    """
    if not isinstance(refmodel, ct.StateSpace) or refmodel.nstates != 3:
        raise TypeError(f"refmodel: expected the 3-state StateSpace "
                        f"reference model of an MRAC law, got "
                        f"{type(refmodel).__name__}")
    return ct.ss(refmodel.A, np.hstack([refmodel.B, twr_input_matrix()]),
                 refmodel.C, np.hstack([refmodel.D, np.zeros((3, 2))]),
                 name=refmodel.name,
                 inputs=[*refmodel.input_labels, *DEFICIT_OUTPUTS],
                 states=list(refmodel.state_labels),
                 outputs=list(refmodel.output_labels))
