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

Both loops clip c to the robot's `CommandLimits` (when given). The PI
loop then stops integrating a channel whose integrator pushes it
further beyond its limit (conditional integration); the adaptive loop
drives its reference model with the demand the clipped command
realises, :math:`\\dot m_{m,j} = a (\\bar d_j - m_{m,j})`,
:math:`\\bar d_j = \\operatorname{sat}(k_j d_j) / k_j`, and adapts on
:math:`\\bar d_j` (Karason & Annaswamy 1994): the error equation is the
unclipped one, so the gain learns the efficiency while clipped too and
does not wind up. The blocks are python-control blocks
like every other: `mrac_control.twr.simulate` runs them continuously
around a robot A that outputs its true velocities (a realistic robot
with a velocity lag, or the dynamic robot), and the sampled loop and
`TrackingController` run their sampled versions (Euler, as every law),
with the measured velocities as inputs.
"""

import dataclasses

import numpy as np

from ...kernel.jit import jitable
from ..._validation import as_positive_scalar, as_vector, lookup
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import Layout, array, real, vector
from ..models.limits import LIMIT_FIELDS, as_limits, clip_pair, limit_params, limited

__all__ = ["InnerLoop", "velocity_pi_loop", "velocity_adaptive_loop",
           "VELOCITY_LOOPS", "DEMAND_SIGNALS", "MEASURED_VELOCITY",
           "LEARNED_EFFICIENCY", "PI_GAINS", "ADAPTIVE_DEFAULTS",
           "inner_loop_block", "inner_loop_outputs", "pi_loop_update",
           "pi_loop_output", "adaptive_loop_update", "adaptive_loop_output",
           "PI_LOOP_LAYOUT", "ADAPTIVE_LOOP_LAYOUT"]

#: Signals the inner loop reads from the outer controller: the demand.
DEMAND_SIGNALS = ["u_d", "r_d"]
#: Robot A's measured body velocities the inner loop closes on.
MEASURED_VELOCITY = ["u_a_true", "r_a_true"]
#: Further outputs of the adaptive loop: the learned efficiencies.
LEARNED_EFFICIENCY = ["Lambda_u", "Lambda_r"]
#: Default gains of `velocity_pi_loop`: (kp_u, kp_r) and (ki_u, ki_r).
#: The turn channel's integral gain is large because a skid-steer robot
#: turns at a small, varying fraction of the commanded rate.
PI_GAINS = {"kp": (0.5, 1.0), "ki": (10.0, 20.0)}
#: Defaults of `velocity_adaptive_loop`: lag a (1/s), learning rates
#: (gamma_u, gamma_r) and the bounds of the learned efficiency. On the
#: Bullet Husky gamma_r = 2000 follows its heading-dependent efficiency
#: more closely on the circle but loses the figure eight; 200 keeps both.
ADAPTIVE_DEFAULTS = {"bandwidth": 10.0, "gamma": (20.0, 200.0),
                     "efficiency_bounds": (0.05, 2.0)}


def _pair(value, name):
    return as_vector(value, name, 2)


#: The parameter vector of `velocity_pi_loop`: the gains (kp_u, kp_r),
#: (ki_u, ki_r) and the limits.
PI_LOOP_LAYOUT = Layout("pi_loop", array("inner_kp", 2, check=_pair),
                        array("inner_ki", 2, check=_pair), *LIMIT_FIELDS)
_P = PI_LOOP_LAYOUT.slots
#: The parameter vector of `velocity_adaptive_loop`: the lag a, the
#: learning rates (gamma_u, gamma_r), the bounds (Lambda_min,
#: Lambda_max) of the learned efficiency and the limits.
ADAPTIVE_LOOP_LAYOUT = Layout(
    "adaptive_loop", real("inner_bandwidth", check=as_positive_scalar),
    array("inner_gamma", 2, check=_pair),
    array("inner_efficiency_bounds", 2, check=_pair), *LIMIT_FIELDS)
_A = ADAPTIVE_LOOP_LAYOUT.slots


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


@jitable
def adaptive_loop_output(t, x, u, theta, y):
    """Write the clipped command c = k d and the efficiencies 1 / k.

    x = (u_m, r_m, k_u, k_r); u = (u_d, r_d, u_a_true, r_a_true);
    theta: `ADAPTIVE_LOOP_LAYOUT`.
    """
    k_min, k_max = _gain_bounds(theta)
    k_u = _bounded(x[2], k_min, k_max)
    k_r = _bounded(x[3], k_min, k_max)
    c_u = k_u * u[0]
    c_r = k_r * u[1]
    u_max, r_max = theta[_A.limit_speed], theta[_A.limit_turn_rate]
    if limited(u_max, r_max):
        c_u, c_r = clip_pair(c_u, c_r, u_max, r_max)
    y[0] = c_u
    y[1] = c_r
    y[2] = 1.0 / k_u
    y[3] = 1.0 / k_r


@jitable
def _gain_bounds(theta):
    """Return (k_min, k_max) = (1 / Lambda_max, 1 / Lambda_min)."""
    bounds = vector(theta, _A.inner_efficiency_bounds, 2)
    return 1.0 / bounds[1], 1.0 / bounds[0]


@jitable
def _bounded(k, k_min, k_max):
    """The gain in use: the state clamped to [k_min, k_max].

    The projection keeps the continuous state there; a sampled (Euler)
    step may overshoot a bound by one step, never the gain in use.
    """
    return min(max(k, k_min), k_max)


@jitable
def _projected(rate, k, k_min, k_max):
    """The rate of k, zeroed where it would leave [k_min, k_max]."""
    if (k >= k_max and rate > 0.0) or (k <= k_min and rate < 0.0):
        return 0.0
    return rate


@jitable
def adaptive_loop_update(t, x, u, theta, dx):
    """Write the reference model's and the gains' derivatives.

    The reference model is driven by the demand the delivered command
    realises, :math:`c_j / k_j` (:math:`= d_j` unless clipped).
    """
    a = theta[_A.inner_bandwidth]
    gamma = vector(theta, _A.inner_gamma, 2)
    k_min, k_max = _gain_bounds(theta)
    u_max, r_max = theta[_A.limit_speed], theta[_A.limit_turn_rate]
    on = limited(u_max, r_max)
    for j in range(2):
        k = _bounded(x[2 + j], k_min, k_max)
        c = k * u[j]
        if on:
            limit = u_max if j == 0 else r_max
            c = min(max(c, -limit), limit)
        demand = c / k
        dx[j] = a * (demand - x[j])
        error = u[2 + j] - x[j]
        dx[2 + j] = _projected(-gamma[j] * error * demand, x[2 + j],
                               k_min, k_max)


_PI = Kernel(pi_loop_update, pi_loop_output, PI_LOOP_LAYOUT.packing(None))
_ADAPTIVE = Kernel(adaptive_loop_update, adaptive_loop_output,
                   ADAPTIVE_LOOP_LAYOUT.packing(None), feedthrough=(0, 1))


def _positive_pair(value, name, allow_zero=False):
    pair = as_vector(value, name, 2)
    if np.any(pair < 0) or (not allow_zero and np.any(pair == 0)):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name}: entries must be {bound}, got "
                         f"{pair.tolist()}")
    return pair


def velocity_pi_loop(kp=None, ki=None, limits=None, name="inner"):
    """Create the fixed-gain inner velocity loop (see the module).

    Parameters
    ----------
    kp : pair of float, optional
        Proportional gains (kp_u, kp_r), >= 0; default ``PI_GAINS['kp']``.
    ki : pair of float, optional
        Integral gains (1/s), > 0; default ``PI_GAINS['ki']``.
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
    >>> from mrac_control import twr
    >>> loop = twr.velocity_pi_loop(kp=(0.0, 0.0), ki=(5.0, 5.0))
    >>> loop.output(0, [0.1, 0.0], [1.0, 0.0, 0.0, 0.0]).tolist()
    [1.5, 0.0]
    """
    kp = _positive_pair(PI_GAINS["kp"] if kp is None else kp, "kp",
                        allow_zero=True)
    ki = _positive_pair(PI_GAINS["ki"] if ki is None else ki, "ki")
    params = {"inner_kp": kp, "inner_ki": ki,
              **limit_params(as_limits(limits))}
    return kernel_system(_PI, params,
                         inputs=DEMAND_SIGNALS + MEASURED_VELOCITY,
                         outputs=["u_a", "r_a"], states=["z_u", "z_r"],
                         name=name)


def velocity_adaptive_loop(bandwidth=None, gamma=None, efficiency_bounds=None,
                           limits=None, name="inner"):
    """Create the adaptive inner velocity loop (see the module).

    Parameters
    ----------
    bandwidth : float, optional
        The lag a (1/s) of the velocity model and its reference model,
        > 0; default ``ADAPTIVE_DEFAULTS['bandwidth']`` (10).
    gamma : pair of float, optional
        Learning rates (gamma_u, gamma_r), > 0; default
        ``ADAPTIVE_DEFAULTS['gamma']``.
    efficiency_bounds : pair of float, optional
        (Lambda_min, Lambda_max), 0 < min < 1 < max: the projection's
        bounds on the learned efficiencies; default (0.05, 2).
    limits : CommandLimits, optional
        Clip the command to them (the reference model then follows the
        demand the clipped command realises).
    name : str, optional
        Block name. Default ``'inner'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``u_d, r_d, u_a_true, r_a_true``; states ``u_m, r_m,
        k_u, k_r`` (start them at ``(0, 0, 1, 1)``: at rest, the nominal
        robot); outputs ``u_a, r_a, Lambda_u, Lambda_r``.
    """
    bandwidth = as_positive_scalar(ADAPTIVE_DEFAULTS["bandwidth"]
                                   if bandwidth is None else bandwidth,
                                   "bandwidth")
    gamma = _positive_pair(ADAPTIVE_DEFAULTS["gamma"] if gamma is None
                           else gamma, "gamma")
    bounds = _positive_pair(ADAPTIVE_DEFAULTS["efficiency_bounds"]
                            if efficiency_bounds is None
                            else efficiency_bounds, "efficiency_bounds")
    if not bounds[0] < 1.0 < bounds[1]:
        raise ValueError(f"efficiency_bounds: expected min < 1 < max (the "
                         f"nominal robot inside), got {bounds.tolist()}")
    params = {"inner_bandwidth": bandwidth, "inner_gamma": gamma,
              "inner_efficiency_bounds": bounds,
              **limit_params(as_limits(limits))}
    return kernel_system(_ADAPTIVE, params,
                         inputs=DEMAND_SIGNALS + MEASURED_VELOCITY,
                         outputs=["u_a", "r_a", *LEARNED_EFFICIENCY],
                         states=["u_m", "r_m", "k_u", "k_r"],
                         gains=["k_u", "k_r"], name=name)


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
        Keywords of that factory (``kp, ki`` or ``bandwidth, gamma,
        efficiency_bounds``); the limits come from the scenario.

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
                   else ("bandwidth", "gamma", "efficiency_bounds"))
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
            Zero integrators (``'pi'``), or the reference model at rest
            and the gains of the nominal robot, ``(0, 0, 1, 1)``.
        """
        if self.kind == "pi":
            return np.zeros(2)
        return np.array([0.0, 0.0, 1.0, 1.0])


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
