"""The adaptive inner velocity loop's kernel and factory.

See `mrac_control.twr.control.inner_loop` for the law. This module
holds its parameter layout, the kernel functions every engine runs
(python, sampled, numba batch) and `velocity_adaptive_loop`.

Three additions to the one-parameter law of that module:

- **Settled adaptation and the servo drive** (`_settled`, ``drive``):
  the gains adapt only once the reference model and the filtered
  measured velocity have settled (`SETTLED`), and a servo drive's
  measured velocity is filtered at the model's rate before it is
  compared with the model (see that module).

- **Under a limit** (``saturation``). While a channel's command k d
  is clipped, the gain no longer acts on the command, only on the
  reference model (driven by the realised demand sat(k d) / k), so the
  gradient step cannot change what the robot does: it fits the
  reference model's lag to the robot's. A robot slower than that lag
  (traction- or torque-limited) still turns the old way after a
  reversal at the limit, e d < 0, the gain grows, the learned
  efficiency collapses toward its lower bound, and the large gain makes
  every demand clip: a bang-bang cycle at the limit that feeds itself.
  ``'conditional'`` (the default) adapts a clipped channel only toward
  bringing its command back inside the limit (the gain may fall, not
  grow, as the PI loop's conditional integration) and compares the
  measured velocity with the realised demand itself,
  :math:`e = m_j - \bar d_j`, not with the reference model: a lag can
  delay the robot's arrival at the demand but cannot make it exceed
  it, so only a robot that delivers more than the gain assumes lowers
  the gain. ``'freeze'`` stops adapting a clipped channel altogether
  (it can then lock on a gain that makes the command clip);
  ``'learn'`` adapts on the realised demand as if unclipped (Karason &
  Annaswamy 1994; the former behaviour, exact when the lag is the
  model's). ``leakage`` (sigma-modification toward the nominal gain
  1) and ``dead_zone`` (no adaptation while ``|e| <= dead_zone``) are
  the textbook robust modifications (Ioannou & Sun 1996, ch. 8-9),
  kept as options.
- **Features in heading** (``harmonics=h``): the turn channel's gain is
  :math:`k_r(\\psi, r_d) = \\theta^T \\phi` with :math:`\\phi = (1,
  \\cos(2\\pi i \\psi / P), \\sin(2\\pi i \\psi / P))_{i=1..h}` of
  period P (``heading_period``, default 90 degrees: the Bullet Husky's
  turning efficiency) and, with ``rate_feature=True``, :math:`|r_d|`
  appended; :math:`\\dot\\theta = -\\gamma_r e \\bar d \\phi`. The loop
  then reads the measured heading ``psi_a``; a period that divides
  2 pi makes the features blind to a wrapped heading.
"""

import numpy as np

from ...kernel.jit import jitable
from ..._validation import as_positive_scalar, as_vector, lookup
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import Layout, array, code, flag, real, vector
from ..models.limits import (LIMIT_FIELDS, as_limits, clip_pair,
                             inside_limit, limit_params, limited)

__all__ = ["velocity_adaptive_loop", "ADAPTIVE_DEFAULTS", "SATURATION_RULES",
           "DRIVES", "adaptive_rates", "SETTLED",
           "adaptive_loop_update", "adaptive_loop_output",
           "ADAPTIVE_LOOP_LAYOUT", "turn_features_count", "adaptive_initial_state", "DEMAND_SIGNALS",
           "MEASURED_VELOCITY", "LEARNED_EFFICIENCY", "HEADING_SIGNAL"]

#: Signals the inner loop reads from the outer controller: the demand.
DEMAND_SIGNALS = ["u_d", "r_d"]
#: Robot A's measured body velocities the inner loop closes on.
MEASURED_VELOCITY = ["u_a_true", "r_a_true"]
#: Further outputs of the adaptive loop: the learned efficiencies.
LEARNED_EFFICIENCY = ["Lambda_u", "Lambda_r"]
#: The measured heading a loop with features in heading reads.
HEADING_SIGNAL = "psi_a"
#: What the gains do on a clipped channel: adapt only inward against the
#: realised demand, stop, or adapt on the realised demand.
SATURATION_RULES = {"conditional": 2, "freeze": 1, "learn": 0}
#: Defaults of `velocity_adaptive_loop`: lag a (1/s), learning rates
#: (gamma_u, gamma_r) and the bounds of the learned efficiency. On the
#: Bullet Husky gamma_r = 2000 follows its heading-dependent efficiency
#: more closely on the circle but loses the figure eight; 200 keeps both.
ADAPTIVE_DEFAULTS = {"bandwidth": 10.0, "gamma": (20.0, 200.0),
                     "efficiency_bounds": (0.05, 2.0),
                     "saturation": "conditional", "leakage": 0.0,
                     "dead_zone": 0.0, "harmonics": 0,
                     "heading_period": np.pi / 2, "rate_feature": False,
                     "drive": "lag"}
#: What the law assumes of the robot's drive: a lag of the command at
#: the model's own rate, or a velocity servo faster than it.
DRIVES = ("lag", "servo")


def _pair(value, name):
    return as_vector(value, name, 2)


def _nonnegative(value, name):
    return as_positive_scalar(value, name, allow_zero=True)


#: The parameter vector of `velocity_adaptive_loop`: the lag a, the
#: learning rates (gamma_u, gamma_r), the bounds (Lambda_min,
#: Lambda_max) of the learned efficiency, the rule under a limit, the
#: leakage, the dead zone, the turn channel's features and the limits.
ADAPTIVE_LOOP_LAYOUT = Layout(
    "adaptive_loop", real("inner_bandwidth", check=as_positive_scalar),
    array("inner_gamma", 2, check=_pair),
    array("inner_efficiency_bounds", 2, check=_pair),
    code("inner_saturation", SATURATION_RULES, default="conditional"),
    real("inner_leakage", default=0.0, check=_nonnegative),
    real("inner_dead_zone", default=0.0, check=_nonnegative),
    real("inner_harmonics", default=0.0),
    real("inner_heading_period", default=np.pi / 2,
         check=as_positive_scalar),
    flag("inner_rate_feature"), flag("inner_servo"), *LIMIT_FIELDS)
_A = ADAPTIVE_LOOP_LAYOUT.slots


@jitable
def _gain_bounds(theta):
    """Return (k_min, k_max) = (1 / Lambda_max, 1 / Lambda_min)."""
    bounds = vector(theta, _A.inner_efficiency_bounds, 2)
    return 1.0 / bounds[1], 1.0 / bounds[0]


@jitable
def _feature(i, theta, psi, demand):
    """Feature i of the turn channel: 1, cos, sin per harmonic, |r_d|."""
    if i == 0:
        return 1.0
    h = int(theta[_A.inner_harmonics])
    if i > 2 * h:
        return abs(demand)
    angle = 2.0 * np.pi * ((i + 1) // 2) * psi / theta[_A.inner_heading_period]
    return np.cos(angle) if i % 2 == 1 else np.sin(angle)


@jitable
def _count(theta):
    """Number of gain states of the turn channel."""
    return (1 + 2 * int(theta[_A.inner_harmonics])
            + int(theta[_A.inner_rate_feature]))


@jitable
def _settled(theta, j, demand, model, measured, filtered):
    """1 while model and robot are settled, 0 from twice `SETTLED` on.

    The law's model, a lag of the command, is exact only for a robot
    faster than the lag; a torque- or grip-limited drive lags more on a
    large change, whatever its efficiency. Its efficiency shows once
    both have settled: the reference model near its demand and the
    filtered velocity near the measured one, within a fraction
    `SETTLED` of the channel's limit (no gate without limits).
    """
    limit = theta[_A.limit_speed] if j == 0 else theta[_A.limit_turn_rate]
    if limit <= 0.0:
        return 1.0
    moving = max(abs(demand - model), abs(measured - filtered))
    return min(max(2.0 - moving / (SETTLED * limit), 0.0), 1.0)


#: How far from settled (a fraction of the limit) the gains still adapt.
SETTLED = 0.1


@jitable
def _filtered(theta, j):
    """Index of channel j's filtered measured velocity (after the gains)."""
    return 3 + _count(theta) + j


@jitable
def _raw_gain(x, u, theta, j):
    """Channel j's gain before clamping: k_u, or theta_r^T phi."""
    if j == 0:
        return x[2]
    psi = u[4] if theta[_A.inner_harmonics] > 0.0 else 0.0
    k = 0.0
    for i in range(_count(theta)):
        k += x[3 + i] * _feature(i, theta, psi, u[1])
    return k


@jitable
def _bounded(k, k_min, k_max):
    """The gain in use: clamped to [k_min, k_max].

    The projection keeps the continuous gain there; a sampled (Euler)
    step may overshoot a bound by one step, never the gain in use.
    """
    return min(max(k, k_min), k_max)


@jitable
def adaptive_loop_output(t, x, u, theta, y):
    """Write the clipped command c = k d and the efficiencies 1 / k.

    x = (u_m, r_m, k_u, theta_r..., u_f, r_f); u = (u_d, r_d, u_a_true,
    r_a_true[, psi_a]); theta: `ADAPTIVE_LOOP_LAYOUT`.
    """
    k_min, k_max = _gain_bounds(theta)
    k_u = _bounded(_raw_gain(x, u, theta, 0), k_min, k_max)
    k_r = _bounded(_raw_gain(x, u, theta, 1), k_min, k_max)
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
def _gain_rates(x, u, theta, j, error, demand, psi, dx, weight, keep=1.0,
                old=0.0):
    """Write channel j's gain rates for `error`, or return their effect.

    With weight < 0 nothing is written: the return value is the rate of
    the gain in use (positive: the command grows). Else each rate is
    ``old * dx + weight * keep * rate``.
    """
    gamma = vector(theta, _A.inner_gamma, 2)[j]
    sigma, zone = theta[_A.inner_leakage], theta[_A.inner_dead_zone]
    grad = 0.0 if abs(error) <= zone else -gamma * error * demand
    first, count = (2, 1) if j == 0 else (3, _count(theta))
    effect = 0.0
    for i in range(count):
        phi = 1.0 if j == 0 else _feature(i, theta, psi, u[1])
        nominal = 1.0 if i == 0 else 0.0
        rate = grad * phi - sigma * (x[first + i] - nominal)
        effect += rate * phi
        if weight >= 0.0:
            # the first write reads nothing: dx may hold anything
            previous = old * dx[first + i] if old != 0.0 else 0.0
            dx[first + i] = previous + weight * keep * rate
    return effect


@jitable
def adaptive_loop_update(t, x, u, theta, dx):
    """Write the reference model's and the gains' derivatives.

    The reference model is driven by the demand the delivered command
    realises, :math:`c_j / k_j` (:math:`= d_j` unless clipped).
    """
    a = theta[_A.inner_bandwidth]
    k_min, k_max = _gain_bounds(theta)
    u_max, r_max = theta[_A.limit_speed], theta[_A.limit_turn_rate]
    on = limited(u_max, r_max)
    rule = theta[_A.inner_saturation]
    psi = u[4] if theta[_A.inner_harmonics] > 0.0 else 0.0
    for j in range(2):
        raw = _raw_gain(x, u, theta, j)
        k = _bounded(raw, k_min, k_max)
        c = k * u[j]
        inside = 1.0
        if on:
            limit = u_max if j == 0 else r_max
            inside = inside_limit(abs(c) / limit)
            c = min(max(c, -limit), limit)
        demand = c / k
        dx[j] = a * (demand - x[j])
        first, count = (2, 1) if j == 0 else (3, _count(theta))
        measured = _filtered(theta, j)
        dx[measured] = a * (u[2 + j] - x[measured])
        # unclipped law (also 'learn'): the reference model's error,
        # once the robot has settled
        velocity = x[measured] if theta[_A.inner_servo] else u[2 + j]
        _gain_rates(x, u, theta, j, velocity - x[j], demand, psi, dx,
                    _settled(theta, j, demand, x[j], u[2 + j],
                             x[measured]))
        if inside < 1.0 and rule != 0.0:
            # clipped (blended in over the layer): 'freeze' holds the
            # gain; 'conditional' lets it fall only, on the error to
            # the realised demand, which a lag cannot fake
            rate = _gain_rates(x, u, theta, j, u[2 + j] - demand, demand,
                               psi, dx, -1.0)
            held = 0.0 if (rule == 1.0 or rate > 0.0) else 1.0
            _gain_rates(x, u, theta, j, u[2 + j] - demand, demand, psi, dx,
                        1.0 - inside, held, inside)
        effect = 0.0
        for i in range(count):
            effect += dx[first + i] * (1.0 if j == 0 else
                                       _feature(i, theta, psi, u[1]))
        if (raw >= k_max and effect > 0.0) or (raw <= k_min and effect < 0.0):
            for i in range(count):
                dx[first + i] = 0.0


_ADAPTIVE = Kernel(adaptive_loop_update, adaptive_loop_output,
                   ADAPTIVE_LOOP_LAYOUT.packing(None), feedthrough=(0, 1, 3))


def _positive_pair(value, name, allow_zero=False):
    pair = as_vector(value, name, 2)
    if np.any(pair < 0) or (not allow_zero and np.any(pair == 0)):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name}: entries must be {bound}, got "
                         f"{pair.tolist()}")
    return pair


def _is_servo(drive):
    lookup(dict.fromkeys(DRIVES), drive, "drive")
    return drive == "servo"


def turn_features_count(harmonics=0, rate_feature=False):
    """Number of gains of the turn channel: 1 + 2 harmonics (+ 1)."""
    return 1 + 2 * int(harmonics) + int(bool(rate_feature))


def _turn_states(harmonics, rate_feature):
    names = ["k_r"]
    for i in range(1, int(harmonics) + 1):
        names += [f"k_r_cos{i}", f"k_r_sin{i}"]
    return names + (["k_r_rate"] if rate_feature else [])


def adaptive_rates(limits=None):
    """Return the default lag a and learning rates for a drive.

    A reference model faster than the drive (which reaches full scale
    only in ``1 / limits.bandwidth`` seconds) is one the robot cannot
    follow, and a gain adapting faster than the model fits the drive's
    lag instead of its efficiency. So a = min(a0, omega) and the rates
    scale with it, gamma = gamma0 a / a0 (`ADAPTIVE_DEFAULTS`).
    """
    a0 = ADAPTIVE_DEFAULTS["bandwidth"]
    a = a0 if limits is None else min(a0, limits.bandwidth)
    return a, np.asarray(ADAPTIVE_DEFAULTS["gamma"], dtype=float) * a / a0


def _options(bandwidth, gamma, efficiency_bounds, saturation, leakage,
             dead_zone, harmonics, heading_period, limits=None):
    """The checked options, defaults filled in."""
    d = ADAPTIVE_DEFAULTS
    lag, rates = adaptive_rates(limits)
    bandwidth = as_positive_scalar(lag if bandwidth is None
                                   else bandwidth, "bandwidth")
    gamma = _positive_pair(rates if gamma is None else gamma, "gamma")
    bounds = _positive_pair(d["efficiency_bounds"] if efficiency_bounds is None
                            else efficiency_bounds, "efficiency_bounds")
    if not bounds[0] < 1.0 < bounds[1]:
        raise ValueError(f"efficiency_bounds: expected min < 1 < max (the "
                         f"nominal robot inside), got {bounds.tolist()}")
    if saturation not in SATURATION_RULES:
        raise ValueError(f"saturation: expected one of "
                         f"{sorted(SATURATION_RULES)}, got {saturation!r}")
    if isinstance(harmonics, bool) or int(harmonics) != harmonics \
            or harmonics < 0:
        raise ValueError(f"harmonics: expected an int >= 0, got "
                         f"{harmonics!r}")
    return {"inner_bandwidth": bandwidth, "inner_gamma": gamma,
            "inner_efficiency_bounds": bounds,
            "inner_saturation": saturation,
            "inner_leakage": _nonnegative(leakage, "leakage"),
            "inner_dead_zone": _nonnegative(dead_zone, "dead_zone"),
            "inner_harmonics": float(int(harmonics)),
            "inner_heading_period": as_positive_scalar(
                d["heading_period"] if heading_period is None
                else heading_period, "heading_period")}


def velocity_adaptive_loop(bandwidth=None, gamma=None, efficiency_bounds=None,
                           limits=None, name="inner", *, saturation="conditional",
                           leakage=0.0, dead_zone=0.0, harmonics=0,
                           heading_period=None, rate_feature=False,
                           drive="lag"):
    """Create the adaptive inner velocity loop (see the module).

    Parameters
    ----------
    bandwidth : float, optional
        The lag a (1/s) of the velocity model and its reference model,
        > 0; default `adaptive_rates`: ``ADAPTIVE_DEFAULTS['bandwidth']``
        (10), or the drive's bandwidth ``limits.bandwidth`` if lower.
    gamma : pair of float, optional
        Learning rates (gamma_u, gamma_r), > 0; default
        ``ADAPTIVE_DEFAULTS['gamma']`` scaled as the lag.
    efficiency_bounds : pair of float, optional
        (Lambda_min, Lambda_max), 0 < min < 1 < max: the projection's
        bounds on the learned efficiencies; default (0.05, 2).
    limits : CommandLimits, optional
        Clip the command to them (the reference model then follows the
        demand the clipped command realises).
    name : str, optional
        Block name. Default ``'inner'``.
    saturation : {'conditional', 'freeze', 'learn'}, optional
        What a clipped channel's gains do: adapt only toward bringing
        the command back inside, on the error against the realised
        demand (``'conditional'``, default); stop (``'freeze'``); adapt
        on the realised demand as if unclipped (``'learn'``).
    leakage : float, optional
        Sigma-modification (1/s), >= 0: each gain leaks toward the
        nominal robot's at this rate. Default 0.
    dead_zone : float, optional
        No adaptation while the velocity error's magnitude is at most
        this, >= 0. Default 0.
    harmonics : int, optional
        Harmonics h >= 0 of the turn channel's features in the measured
        heading (the loop then reads ``psi_a``). Default 0: one gain.
    heading_period : float, optional
        Period P (rad) of those features, > 0; default pi / 2.
    rate_feature : bool, optional
        Add the feature :math:`|r_d|` to the turn channel. Default False.
    drive : {'lag', 'servo'}, optional
        The robot's drive: a lag of the command at rate `bandwidth`
        (``'lag'``, default: the law compares the measured velocity with
        the reference model) or a velocity servo faster than that
        (``'servo'``: the law compares the measured velocity filtered at
        that rate, which a fast robot does not lead; a physics robot's).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``u_d, r_d, u_a_true, r_a_true`` (and ``psi_a`` with
        harmonics); states ``u_m, r_m, k_u, k_r``, with features
        ``k_r_cos1, k_r_sin1, ..., k_r_rate``, then the filtered measured
        velocities ``u_f, r_f`` (start them at rest and the gains at the
        nominal robot, `InnerLoop.initial_state`); outputs ``u_a, r_a,
        Lambda_u, Lambda_r`` (the learned efficiencies at the current
        heading and demand).

    Raises
    ------
    ValueError
        For an option out of its range (the message names it).
    """
    limits = as_limits(limits)
    params = {**_options(bandwidth, gamma, efficiency_bounds, saturation,
                         leakage, dead_zone, harmonics, heading_period,
                         limits),
              "inner_rate_feature": bool(rate_feature),
              "inner_servo": _is_servo(drive),
              **limit_params(limits)}
    inputs = DEMAND_SIGNALS + MEASURED_VELOCITY + (
        [HEADING_SIGNAL] if params["inner_harmonics"] else [])
    gains = ["k_u"] + _turn_states(harmonics, rate_feature)
    states = ["u_m", "r_m", *gains, "u_f", "r_f"]
    return kernel_system(_ADAPTIVE, params, inputs=inputs,
                         outputs=["u_a", "r_a", *LEARNED_EFFICIENCY],
                         states=states, gains=gains, name=name)


def adaptive_initial_state(harmonics=0, rate_feature=False):
    """The loop's initial state: at rest, the nominal robot (gain 1)."""
    x = np.zeros(5 + turn_features_count(harmonics, rate_feature))
    x[2] = x[3] = 1.0
    return x
