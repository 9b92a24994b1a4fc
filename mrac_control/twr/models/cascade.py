"""Robot A as a cascade: an inner velocity loop driving the dynamic robot.

`dynamic_robot_a` builds robot A of the tracking loop from the
torque-driven `dynamic_robot` and an inner velocity loop, fixed-gain
(`velocity_pi`) or adaptive (`velocity_mrac`), with the kinematic
robot's signals, so that any kinematic controller closes the loop
around it. `DynamicRobot` is the same choice as a scenario's ``robot``:
``scenario.replace(robot=DynamicRobot(...))`` runs every controller,
`simulate` and the fast paths on it.
"""

import dataclasses

import control as ct
import numpy as np

from ..._validation import as_positive_scalar, as_vector
from ...blocks.gains import initial_state
from .dynamic import (DYNAMIC_EXTRA_OUTPUTS, DynamicOptions, dynamic_robot,
                      pi_robot_a)
from .velocity_mrac import velocity_mrac

__all__ = ["dynamic_robot_a", "DynamicRobot", "INNER_LOOPS",
           "DYNAMIC_OUTPUTS"]

#: Inner velocity loops of `dynamic_robot_a`.
INNER_LOOPS = ("pi", "mrac")
#: Outputs of `dynamic_robot_a` after the posture ``x_a, y_a, psi_a``.
DYNAMIC_OUTPUTS = ["u_a_true", "r_a_true", *DYNAMIC_EXTRA_OUTPUTS]


def _options(value, label):
    if not isinstance(value, DynamicOptions):
        raise TypeError(f"{label}: expected a DynamicOptions, got "
                        f"{type(value).__name__}")
    return value


def _inner(value):
    if value not in INNER_LOOPS:
        raise ValueError(f"inner: expected one of {INNER_LOOPS}, got "
                         f"{value!r}")
    return value


def dynamic_robot_a(options=None, nominal=None, bandwidth=20.0, inner="pi",
                    gamma=None, name="robot_a"):
    """Return robot A as the cascade velocity loop -> dynamic robot.

    One block with the kinematic robot's signals: inputs ``u_a, r_a``;
    outputs ``x_a, y_a, psi_a``, then `DYNAMIC_OUTPUTS` (the true
    velocities, the wheel speeds and the applied torques), so that
    ``tracking_loop(..., robot_a=dynamic_robot_a(...))`` closes any
    kinematic controller around the inner loop.

    Parameters
    ----------
    options : DynamicOptions, optional
        The true robot (default `DynamicOptions()`), with its payload
        changes.
    nominal : DynamicOptions, optional
        The design model of the inner loop; default `options` (the
        inner loop knows the robot).
    bandwidth : float, optional
        Bandwidth omega_c (rad/s) of the inner loop, > 0. Default 20.
    inner : {'pi', 'mrac'}, optional
        The inner loop. ``'pi'`` (default): `velocity_pi`, fixed gains
        for the nominal m, I (one kernel, states ``x_a_true, ..., r_a_true, z_v,
        z_w``). ``'mrac'``: `velocity_mrac`, adaptive (an interconnect
        of the robot, block ``dynamic``, and the loop, block
        ``velocity_mrac``).
    gamma : float, optional
        Learning rate of ``'mrac'``; default
        `mrac_control.twr.models.velocity_mrac.DEFAULT_VELOCITY_GAMMA`.
    name : str, optional
        Block name. Default ``'robot_a'``.

    Returns
    -------
    control.InputOutputSystem
        A kernel block (``'pi'``) or an interconnected system
        (``'mrac'``) named `name`.

    Raises
    ------
    TypeError
        If `options` or `nominal` is not a DynamicOptions.
    ValueError
        If `inner` is unknown or `bandwidth`, `gamma` not > 0.
    """
    options = _options(DynamicOptions() if options is None else options,
                       "options")
    nominal = _options(options if nominal is None else nominal, "nominal")
    bandwidth = as_positive_scalar(bandwidth, "bandwidth")
    if _inner(inner) == "pi":
        if gamma is not None:
            raise ValueError("gamma: only the 'mrac' inner loop has a "
                             "learning rate")
        return pi_robot_a(options, nominal, bandwidth, name=name)
    outputs = ["x_a", "y_a", "psi_a", *DYNAMIC_OUTPUTS]
    robot = dynamic_robot(options, outputs=["x_a", "y_a", "psi_a",
                                            "u_a_true", "r_a_true",
                                            *DYNAMIC_EXTRA_OUTPUTS])
    loop = velocity_mrac(nominal, bandwidth, gamma)
    return ct.interconnect([robot, loop], inputs=["u_a", "r_a"],
                           outputs=outputs, name=name)


@dataclasses.dataclass(frozen=True)
class DynamicRobot:
    """The dynamic robot A of a scenario and its inner velocity loop.

    ``Scenario(robot=DynamicRobot(...))`` makes robot A
    `dynamic_robot_a` with these arguments, for every controller.

    Parameters
    ----------
    options : DynamicOptions
        The true robot. Default `DynamicOptions()`.
    nominal : DynamicOptions or None
        The inner loop's design model; None (default): `options`.
    inner : {'pi', 'mrac'}
        The inner loop. Default ``'pi'``.
    bandwidth : float
        Its omega_c (rad/s). Default 20.
    gamma : float or None
        Learning rate of ``'mrac'`` (None: the default).
    """

    options: DynamicOptions = dataclasses.field(
        default_factory=DynamicOptions)
    nominal: object = None
    inner: str = "pi"
    bandwidth: float = 20.0
    gamma: object = None

    def __post_init__(self):
        self.check()

    def check(self):
        """Validate the fields; return the robot (checked).

        Returns
        -------
        DynamicRobot
            The robot itself (its fields need no normalising).
        """
        _options(self.options, "options")
        if self.nominal is not None:
            _options(self.nominal, "nominal")
        _inner(self.inner)
        as_positive_scalar(self.bandwidth, "bandwidth")
        if self.gamma is not None:
            if self.inner != "mrac":
                raise ValueError("gamma: only the 'mrac' inner loop has a "
                                 "learning rate")
            as_positive_scalar(self.gamma, "gamma")
        return self

    def replace(self, **changes):
        """Return a copy with some fields changed (and checked).

        Parameters
        ----------
        **changes
            New values of fields, e.g. ``inner='mrac'``.

        Returns
        -------
        DynamicRobot
            The copy; an unknown field raises `TypeError`.
        """
        return dataclasses.replace(self, **changes)

    def block(self, name="robot_a"):
        """Return robot A, `dynamic_robot_a` of these fields.

        Parameters
        ----------
        name : str, optional
            Block name. Default ``'robot_a'``.

        Returns
        -------
        control.InputOutputSystem
            See `dynamic_robot_a`.
        """
        return dynamic_robot_a(self.options, self.nominal, self.bandwidth,
                               self.inner, self.gamma, name=name)

    def initial_state(self, posture):
        """Return the initial state of `block` at a posture, at rest.

        Parameters
        ----------
        posture : array_like, (3,)
            Initial posture (x, y, psi) of robot A.

        Returns
        -------
        ndarray
            The posture, zero velocities, then the inner loop's state
            (PI integrators at zero; the adaptive law at its matching
            gains, the reference model at rest).
        """
        posture = as_vector(posture, "posture", 3)
        if self.inner == "pi":
            return np.concatenate([posture, np.zeros(4)])
        return initial_state(self.block(), {
            "dynamic": np.concatenate([posture, np.zeros(2)])})
