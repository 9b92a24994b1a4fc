"""Hold an MRAC law's gains while its demand is clipped.

The MRAC error equation :math:`\\dot e = A_m e + B\\, \\Delta\\Theta\\,
\\bar\\phi` assumes that the robot receives the law's input. While the
command is clipped to a limit it does not, and the tracking error grows
from what the robot cannot do, not from a wrong gain; a law that keeps
adapting then learns from that error alone (the gains wind up), as an
integrator would. The integral laws stop integrating there
(`mrac_control.twr.models.limits.windup_gate`); `adaptation_gate` is the
same rule for the adaptive laws: its output ``adapt`` multiplies every
gain rate of a law built with ``adapt_input=True``
(`mrac_control.adaptive_law`).

The gate is a first-order lag, :math:`\\dot g = (c - g) / \\tau`, of
how far the demand is inside its limits: :math:`c = 1` while the deficit
du is zero, falling linearly to 0 as a deficit grows to
`SATURATION_LAYER` of its channel's limit (the boundary layer of the
adaptive inner loop's clipped channel, `inside_limit`: an on/off gate chatters on
the limit, the gains held and released at every step). The lag is
there because the law's outputs read their inputs: a gate without a
state, read by the law from the command its outputs form, would close
an algebraic loop. `CommandLimits` with
``hold_gains=True`` adds it to every MRAC law of
`mrac_control.twr.CONTROLLERS`.

`clip_gate` (``hold_gains='outward'``) is the same lag per channel, of
the signed fraction by which the law's output u_j is clipped,
:math:`c_j = -\\operatorname{sign}(du_j)\\,(1 - \\text{inside}_j)`: a
law built with ``adapt_input='outward'`` holds only the gains of a
clipped channel, and only against pushing its demand further out (the
conditional integration of the PI loop, for the gains). The sign is the
command block's: the robot's demand is u_b - u_1 and r_b - u_2, so a
demand above its limit (du_j > 0) is a law output below its own.
"""

from ..._validation import as_positive_scalar
from ...kernel.jit import jitable
from ...kernel.kernel import Kernel, kernel_of, kernel_system
from ...kernel.layout import Layout, real
from ..models.limits import (DEFICIT_OUTPUTS, LIMIT_FIELDS, CommandLimits,
                             inside_limit, limit_params)

__all__ = ["adaptation_gate", "clip_gate", "holds_gains", "gate_target",
           "clip_target", "sampled_gate", "GATE_TIME_CONSTANT", "GATE_LAYOUT",
           "ADAPT_SIGNAL", "CLIP_SIGNALS"]

#: Time constant of the gate (s): the gains stop within a few of it.
GATE_TIME_CONSTANT = 0.02
#: The gate's output, the input ``adapt`` of a law.
ADAPT_SIGNAL = "adapt"
#: The outputs of `clip_gate`, the inputs ``clip[j]`` of a law.
CLIP_SIGNALS = ["clip[0]", "clip[1]"]
#: The parameter vector of `adaptation_gate`: the time constant, the limits.
GATE_LAYOUT = Layout("adaptation_gate",
                     real("gate_time_constant", check=as_positive_scalar),
                     *LIMIT_FIELDS)
_G = GATE_LAYOUT.slots


@jitable
def gate_target(du_u, du_r, u_max, r_max):
    """c: 1 without a deficit, 0 from `SATURATION_LAYER` of a limit on.

    The deficit du of a clipped channel is how far its demand is beyond
    the limit, so c is `inside_limit` of the demand's ratio to it.
    """
    c = 1.0
    for deficit, limit in ((du_u, u_max), (du_r, r_max)):
        if limit > 0.0:
            c = min(c, inside_limit(1.0 + abs(deficit) / limit))
    return c


@jitable
def adaptation_gate_update(t, x, u, theta, dx):
    """Write g' = (c - g) / tau for the deficit u = du (`gate_target`)."""
    target = gate_target(u[0], u[1], theta[_G.limit_speed],
                         theta[_G.limit_turn_rate])
    dx[0] = (target - x[0]) / theta[_G.gate_time_constant]


@jitable
def adaptation_gate_output(t, x, u, theta, y):
    """Write the gate g (its state)."""
    y[0] = x[0]


_GATE = Kernel(adaptation_gate_update, adaptation_gate_output,
               GATE_LAYOUT.packing(None), feedthrough=False)


@jitable
def clip_target(deficit, limit):
    """The signed clip of a law output whose command misses `deficit`.

    0 inside the limit, -1 from `SATURATION_LAYER` beyond the upper
    limit (du > 0: the law's output is below its own range), +1 beyond
    the lower one; `inside_limit` in between.
    """
    if limit <= 0.0 or deficit == 0.0:
        return 0.0
    depth = 1.0 - inside_limit(1.0 + abs(deficit) / limit)
    return -depth if deficit > 0.0 else depth


@jitable
def clip_gate_update(t, x, u, theta, dx):
    """Write c_j' = (clip_target(du_j) - c_j) / tau per channel."""
    tau = theta[_G.gate_time_constant]
    dx[0] = (clip_target(u[0], theta[_G.limit_speed]) - x[0]) / tau
    dx[1] = (clip_target(u[1], theta[_G.limit_turn_rate]) - x[1]) / tau


@jitable
def clip_gate_output(t, x, u, theta, y):
    """Write the clips (the states)."""
    y[0] = x[0]
    y[1] = x[1]


_CLIP = Kernel(clip_gate_update, clip_gate_output, GATE_LAYOUT.packing(None),
               feedthrough=False)


def adaptation_gate(limits, time_constant=GATE_TIME_CONSTANT,
                    name="adaptation_gate"):
    """Create the block that holds the MRAC gains while clipped.

    Parameters
    ----------
    limits : CommandLimits
        The limits the deficit is measured against.
    time_constant : float, optional
        tau of the gate's lag (s), > 0. Default `GATE_TIME_CONSTANT`.
    name : str, optional
        Name of the block.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``du[0], du[1]`` (the deficit of
        `mrac_control.twr.models.limits.limited_command`), one state and
        output ``adapt``, starting at 1 (adapting).

    Raises
    ------
    ValueError
        If `time_constant` is not a finite number > 0.
    TypeError
        If `limits` is not a `CommandLimits`.
    """
    return _gate_system(_gate_params(limits, time_constant), name)


def clip_gate(limits, time_constant=GATE_TIME_CONSTANT, name="clip_gate"):
    """Create the block that tells an MRAC law how far each output clips.

    Parameters
    ----------
    limits : CommandLimits
        The limits the deficit is measured against.
    time_constant : float, optional
        tau of the lag (s), > 0. Default `GATE_TIME_CONSTANT`.
    name : str, optional
        Name of the block.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``du[0], du[1]``; states and outputs `CLIP_SIGNALS`,
        starting at 0 (nothing clipped); see `clip_target`.

    Raises
    ------
    ValueError
        If `time_constant` is not a finite number > 0.
    TypeError
        If `limits` is not a `CommandLimits`.
    """
    return _gate_system(_gate_params(limits, time_constant), name, _CLIP)


def _gate_params(limits, time_constant):
    """The checked parameters of a gate: its lag and the limits."""
    if not isinstance(limits, CommandLimits):
        raise TypeError(f"limits: expected a CommandLimits, got "
                        f"{type(limits).__name__}")
    tau = as_positive_scalar(time_constant, "time_constant")
    return {"gate_time_constant": tau, **limit_params(limits)}


def _gate_system(params, name, kernel=_GATE):
    signals = [ADAPT_SIGNAL] if kernel is _GATE else list(CLIP_SIGNALS)
    return kernel_system(kernel, params, name=name,
                         inputs=list(DEFICIT_OUTPUTS), outputs=signals,
                         states=signals,
                         initial_state=[1.0] if kernel is _GATE
                         else [0.0, 0.0])


def holds_gains(scenario):
    """True if the scenario's limits ask the MRAC laws to hold gains.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    bool
        True when ``scenario.limits.hold_gains`` is True or
        ``'outward'`` (False without limits).
    """
    return scenario.limits is not None and scenario.limits.hold_gains \
        is not False


def sampled_gate(block, sample_time):
    """Return `block` ready to be sampled at `sample_time`.

    An `adaptation_gate` or `clip_gate` gets a lag no shorter than the
    sample time: its
    Euler step :math:`g_{k+1} = g_k + T_s (c_k - g_k) / \\tau` then
    neither overshoots nor oscillates (with :math:`\\tau = T_s` it is
    the one-sample delay :math:`g_{k+1} = c_k`). Any other block is
    returned as it is.

    Parameters
    ----------
    block : control.InputOutputSystem
    sample_time : float
        Ts > 0 (s).

    Returns
    -------
    control.InputOutputSystem
    """
    kernel = kernel_of(block)
    if kernel is not _GATE and kernel is not _CLIP:
        return block
    params = dict(block.params)
    params["gate_time_constant"] = max(params["gate_time_constant"],
                                       float(sample_time))
    return _gate_system(params, block.name, kernel)
