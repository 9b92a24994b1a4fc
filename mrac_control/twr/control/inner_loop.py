"""Inner velocity loops on robot A's measured body velocities.

The outer controller asks for body velocities :math:`d = (u_d, r_d)`;
a real robot delivers others: a skid-steer robot turns at a fraction
:math:`\\Lambda_r` of the commanded rate (its turning efficiency), and
every robot lags. When the robot's body velocities :math:`m = (u, r)`
are measured (wheel odometry, an IMU), an inner loop closes on them and
sends the robot the command :math:`c = (u_a, r_a)`. Per channel j:

``'pi'`` (`velocity_pi_loop`), fixed gains:

.. math::

    c_j = d_j + k_{p,j} (d_j - m_j) + k_{i,j} z_j, \\qquad
    \\dot z_j = d_j - m_j .

``'adaptive'`` (`velocity_adaptive_loop`), MRAC with an unknown input
effectiveness: the channel is modelled as :math:`\\dot m_j = a (\\Lambda_j
c_j - m_j)` with the lag a known and :math:`\\Lambda_j > 0` unknown
(:math:`B \\Lambda` with B = a). With the reference model
:math:`\\dot m_{m,j} = a (d_j - m_{m,j})` and :math:`c_j = k_j d_j`, the
ideal gain is :math:`k_j^* = 1 / \\Lambda_j` and the law

.. math::

    \\dot k_j = \\operatorname{Proj}(-\\gamma_j e_j d_j), \\qquad
    e_j = m_j - m_{m,j},

with :math:`V = e^2 / 2 + a \\Lambda (k - k^*)^2 / (2 \\gamma)` gives
:math:`\\dot V = -a e^2` (Lavretsky & Wise 2013, ch. 9), the projection
keeping :math:`k_j` in :math:`[1/\\Lambda_{max}, 1/\\Lambda_{min}]`, so
the learned efficiency :math:`\\hat\\Lambda_j = 1 / k_j` stays positive
and bounded. The block outputs it (``Lambda_u``, ``Lambda_r``).

The model's lag holds for a robot that lags its command at the model's
rate (``drive='lag'``, the default: a model robot with a time constant
1 / a). A physics robot's wheels are velocity servos, faster than any
such lag for a small change and slower for a large one (the drive
reaches a new speed only at its acceleration). So with
``drive='servo'`` (the physics runs' choice for a robot that turns on
its wheels; a skid steer, which turns by sliding them, keeps 'lag') the
law compares
the measured velocity filtered at the same rate, :math:`\\dot m_{f,j} =
a (m_j - m_{f,j})`, whose error equation is the one above with the
filter as the known lag; a robot faster than the filter neither leads
nor slows the model, so the loop adds no lag to the outer loop. Both
adapt only once model and robot have settled, reference model within
a tenth of the channel's limit of its demand and the filtered velocity
within as much of the measured one: during a large change the error
says how fast the drive accelerates, not how much of the command it
delivers, and adapting on it drives the gain into a cycle at the
limits. With the drive's bandwidth known (``limits.acceleration``) the
lag is at most that bandwidth, a = min(10, omega), the learning rates
scaled with it; the PI loop's integral gains likewise.

Both loops clip c to the robot's `CommandLimits` (when given). The PI
loop then stops integrating a channel whose integrator pushes it
further beyond its limit (conditional integration); the adaptive loop
drives its reference model with the demand the clipped command
realises, :math:`\\dot m_{m,j} = a (\\bar d_j - m_{m,j})`,
:math:`\\bar d_j = \\operatorname{sat}(k_j d_j) / k_j` (Karason &
Annaswamy 1994), and, while clipped, lets the gain only fall (bring
the command back inside), on the error :math:`m_j - \\bar d_j` against
the realised demand itself (``saturation='conditional'``): adapting
as if unclipped makes a robot slower than the model's lag drive the
learned efficiency to its lower bound in a bang-bang cycle at the
limit (`mrac_control.twr.control.inner_adaptive`, which also holds
the option of features in the measured heading, ``harmonics``). The
blocks are python-control blocks
like every other: `mrac_control.twr.simulate` runs them continuously
around a robot A that outputs its true velocities (a realistic robot
with a velocity lag, or the dynamic robot), and the sampled loop and
`TrackingController` run their sampled versions (Euler, as every law),
with the measured velocities as inputs.
"""

import dataclasses

import numpy as np

from ...kernel.jit import jitable
from ..._validation import as_vector, lookup
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import Layout, array, vector
from ..models.limits import LIMIT_FIELDS, as_limits, clip_pair, limit_params, limited
from .inner_adaptive import (ADAPTIVE_DEFAULTS, ADAPTIVE_LOOP_LAYOUT,
                             DEMAND_SIGNALS, HEADING_SIGNAL,
                             LEARNED_EFFICIENCY, MEASURED_VELOCITY,
                             SATURATION_RULES, _positive_pair,
                             adaptive_initial_state, adaptive_loop_output,
                             adaptive_loop_update, velocity_adaptive_loop)

__all__ = ["InnerLoop", "velocity_pi_loop", "velocity_adaptive_loop",
           "VELOCITY_LOOPS", "DEMAND_SIGNALS", "MEASURED_VELOCITY",
           "LEARNED_EFFICIENCY", "PI_GAINS", "ADAPTIVE_DEFAULTS",
           "inner_loop_block", "inner_loop_outputs", "pi_loop_update",
           "pi_loop_output", "adaptive_loop_update", "adaptive_loop_output",
           "PI_LOOP_LAYOUT", "ADAPTIVE_LOOP_LAYOUT", "SATURATION_RULES",
           "HEADING_SIGNAL", "ADAPTIVE_OPTIONS", "pi_integral_gains"]

#: Default gains of `velocity_pi_loop`: (kp_u, kp_r) and (ki_u, ki_r).
#: The turn channel's integral gain is large because a skid-steer robot
#: turns at a small, varying fraction of the commanded rate.
PI_GAINS = {"kp": (0.5, 1.0), "ki": (10.0, 20.0)}


def _pair(value, name):
    return as_vector(value, name, 2)


#: The parameter vector of `velocity_pi_loop`: the gains (kp_u, kp_r),
#: (ki_u, ki_r) and the limits.
PI_LOOP_LAYOUT = Layout("pi_loop", array("inner_kp", 2, check=_pair),
                        array("inner_ki", 2, check=_pair), *LIMIT_FIELDS)
_P = PI_LOOP_LAYOUT.slots


@jitable
def pi_loop_output(t, x, u, theta, y):
    """Write the clipped command c = d + kp (d - m) + ki z.

    u = (u_d, r_d, u_m, r_m); theta: `PI_LOOP_LAYOUT`.
    """
    kp, ki = vector(theta, _P.inner_kp, 2), vector(theta, _P.inner_ki, 2)
    c_u = u[0] + kp[0] * (u[0] - u[2]) + ki[0] * x[0]
    c_r = u[1] + kp[1] * (u[1] - u[3]) + ki[1] * x[1]
    u_max, r_max = theta[_P.limit_speed], theta[_P.limit_turn_rate]
    if limited(u_max, r_max):
        c_u, c_r = clip_pair(c_u, c_r, u_max, r_max)
    y[0] = c_u
    y[1] = c_r


@jitable
def _frozen(raw, error, limit, on):
    """True if a clipped channel's integrator would push it further."""
    return on and abs(raw) > limit and raw * error > 0.0


@jitable
def pi_loop_update(t, x, u, theta, dz):
    """Write dz = d - m per channel, 0 where clipping winds it up."""
    kp, ki = vector(theta, _P.inner_kp, 2), vector(theta, _P.inner_ki, 2)
    u_max, r_max = theta[_P.limit_speed], theta[_P.limit_turn_rate]
    on = limited(u_max, r_max)
    e_u = u[0] - u[2]
    e_r = u[1] - u[3]
    raw_u = u[0] + kp[0] * e_u + ki[0] * x[0]
    raw_r = u[1] + kp[1] * e_r + ki[1] * x[1]
    dz[0] = 0.0 if _frozen(raw_u, e_u, u_max, on) else e_u
    dz[1] = 0.0 if _frozen(raw_r, e_r, r_max, on) else e_r


def pi_integral_gains(kp, limits=None):
    """Return the default integral gains for `kp` on a drive.

    On an efficiency-one robot the loop's integral pole sits at
    :math:`k_i / (1 + k_p)`; a drive that reaches full scale only in
    ``1 / limits.bandwidth`` seconds cannot follow a pole faster than
    that, and an integrator that outruns it winds up against the
    acceleration limit into a cycle. So
    :math:`k_{i,j} = \\min(k_{i,j}^0, (1 + k_{p,j})\\,\\omega / 2)`,
    :math:`\\omega` the drive's bandwidth, :math:`k^0` `PI_GAINS`.
    """
    ki = np.array(PI_GAINS["ki"], dtype=float)
    bandwidth = np.inf if limits is None else limits.bandwidth
    return np.minimum(ki, (1.0 + np.asarray(kp, dtype=float))
                      * PI_POLE_FRACTION * bandwidth)


#: The PI loop's integral pole as a fraction of the drive's bandwidth.
PI_POLE_FRACTION = 0.5


_PI = Kernel(pi_loop_update, pi_loop_output, PI_LOOP_LAYOUT.packing(None))


def velocity_pi_loop(kp=None, ki=None, limits=None, name="inner"):
    """Create the fixed-gain inner velocity loop (see the module).

    Parameters
    ----------
    kp : pair of float, optional
        Proportional gains (kp_u, kp_r), >= 0; default ``PI_GAINS['kp']``.
    ki : pair of float, optional
        Integral gains (1/s), > 0; default `pi_integral_gains` (the
        drive's bandwidth caps ``PI_GAINS['ki']``).
    limits : CommandLimits, optional
        Clip the command to them (and stop integrating a clipped
        channel).
    name : str, optional
        Block name. Default ``'inner'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``u_d, r_d, u_a_true, r_a_true``; states ``z_u, z_r``;
        outputs ``u_a, r_a``.

    Examples
    --------
    >>> from mrac_control.twr.control.inner_loop import velocity_pi_loop
    >>> loop = velocity_pi_loop(kp=(0.0, 0.0), ki=(5.0, 5.0))
    >>> loop.output(0, [0.1, 0.0], [1.0, 0.0, 0.0, 0.0]).tolist()
    [1.5, 0.0]
    """
    limits = as_limits(limits)
    kp = _positive_pair(PI_GAINS["kp"] if kp is None else kp, "kp",
                        allow_zero=True)
    ki = _positive_pair(pi_integral_gains(kp, limits) if ki is None else ki,
                        "ki")
    params = {"inner_kp": kp, "inner_ki": ki, **limit_params(limits)}
    return kernel_system(_PI, params,
                         inputs=DEMAND_SIGNALS + MEASURED_VELOCITY,
                         outputs=["u_a", "r_a"], states=["z_u", "z_r"],
                         name=name)


#: Options of `velocity_adaptive_loop` an `InnerLoop` takes.
ADAPTIVE_OPTIONS = ("bandwidth", "gamma", "efficiency_bounds", "saturation",
                    "leakage", "dead_zone", "harmonics", "heading_period",
                    "rate_feature", "drive")
#: The inner loops by name.
VELOCITY_LOOPS = ("pi", "adaptive")


@dataclasses.dataclass(frozen=True)
class InnerLoop:
    """An inner velocity loop, chosen by name, with its options.

    ``Scenario(inner_loop=InnerLoop('adaptive'))`` (or just
    ``inner_loop='adaptive'``) closes it under every controller.

    Parameters
    ----------
    kind : {'pi', 'adaptive'}
        `velocity_pi_loop` or `velocity_adaptive_loop`.
    options : dict
        Keywords of that factory (``kp, ki`` or `ADAPTIVE_OPTIONS`:
        ``bandwidth, gamma, efficiency_bounds, saturation, leakage,
        dead_zone, harmonics, heading_period, rate_feature``); the
        limits come from the scenario.

    Raises
    ------
    ValueError
        For an unknown kind, or an option the kind does not have.
    """

    kind: str = "pi"
    options: dict = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        lookup(dict.fromkeys(VELOCITY_LOOPS), self.kind, "inner_loop")
        if not isinstance(self.options, dict):
            raise TypeError(f"options: expected a dict, got "
                            f"{type(self.options).__name__}")
        allowed = (("kp", "ki") if self.kind == "pi"
                   else ADAPTIVE_OPTIONS)
        unknown = sorted(set(self.options) - set(allowed))
        if unknown:
            raise ValueError(f"options: {unknown} are not options of the "
                             f"{self.kind!r} inner loop; it has "
                             f"{list(allowed)}")
        self.block()  # checks the values

    def block(self, limits=None, name="inner"):
        """Return the loop's block for the given limits.

        Parameters
        ----------
        limits : CommandLimits, optional
            Clip the loop's command to them.
        name : str, optional
            Block name. Default ``'inner'``.

        Returns
        -------
        control.NonlinearIOSystem
            `velocity_pi_loop` or `velocity_adaptive_loop` of the options.
        """
        factory = (velocity_pi_loop if self.kind == "pi"
                   else velocity_adaptive_loop)
        return factory(**self.options, limits=limits, name=name)

    def initial_state(self):
        """Return the block's initial state.

        Returns
        -------
        ndarray
            Zero integrators (``'pi'``), or the reference model and the
            filtered velocities at rest and the gains of the nominal
            robot, ``(0, 0, 1, 1, 0, 0)`` (the features' weights, if any,
            0, before the filtered velocities).
        """
        if self.kind == "pi":
            return np.zeros(2)
        return adaptive_initial_state(self.options.get("harmonics", 0),
                                      self.options.get("rate_feature", False))


def as_inner_loop(value, name="inner_loop"):
    """Return `value` (None, a name or an InnerLoop) as InnerLoop or None."""
    if value is None or isinstance(value, InnerLoop):
        return value
    if isinstance(value, str):
        return InnerLoop(value)
    raise TypeError(f"{name}: expected None, one of {VELOCITY_LOOPS} or an "
                    f"InnerLoop, got {type(value).__name__}")


def inner_loop_outputs(inner_loop):
    """Return the loop outputs an inner loop adds (demand, learned Lambda).

    Parameters
    ----------
    inner_loop : None, str or InnerLoop

    Returns
    -------
    list of str
        ``u_d, r_d`` (and ``Lambda_u, Lambda_r`` for ``'adaptive'``);
        empty without an inner loop.
    """
    inner_loop = as_inner_loop(inner_loop)
    if inner_loop is None:
        return []
    return DEMAND_SIGNALS + (LEARNED_EFFICIENCY
                             if inner_loop.kind == "adaptive" else [])


def inner_loop_block(inner_loop, limits=None):
    """Return the block of a scenario's inner loop and its initial state.

    Parameters
    ----------
    inner_loop : None, str or InnerLoop
    limits : CommandLimits, optional

    Returns
    -------
    block : control.NonlinearIOSystem or None
    state : ndarray or None
    """
    inner_loop = as_inner_loop(inner_loop)
    if inner_loop is None:
        return None, None
    return inner_loop.block(limits), inner_loop.initial_state()
