"""Discrete-time versions of the continuous MRAC blocks.

A sampled controller runs the laws once per sample time Ts. The gain
update of a continuous law, :math:`\\dot K = f(t, K, v)` (v: the law's
inputs), becomes a difference equation by one of two stated rules
(`DISCRETIZATIONS`); the equations are not re-typed: the discrete block
calls the continuous block's own update and output functions, so the
law has one source of truth. Static blocks (posture error, baselines)
are re-labelled with the sample time, since sampling a static map only
evaluates it at the samples.
"""

import control as ct
import numpy as np

from .._validation import as_sample_time, check_system_keywords, lookup
from .gains import block_info, gain_layout, initial_state

__all__ = ["DISCRETIZATIONS", "discretize_law", "sample_static", "discretize"]

#: Rules of `discretize_law`: name -> one-line description.
DISCRETIZATIONS = {
    "euler": "forward Euler: K[k+1] = K[k] + Ts f(K[k], v[k])",
    "trapezoidal": "trapezoidal (Tustin): K[k+1] = K[k] + Ts/2 (f[k] + f[k+1])",
}


def _euler(law, Ts):
    rate, out = law.updfcn, law.outfcn

    def updfcn(t, gains, signals, params):
        return gains + Ts * rate(t, gains, signals, params)

    return updfcn, out


def _trapezoidal(law, Ts):
    # The state z holds the gains half a step behind: the gains used at
    # sample k are K[k] = z[k] + Ts/2 f[k], and z[k+1] = K[k] + Ts/2 f[k],
    # so that K[k+1] - K[k] = Ts/2 (f[k] + f[k+1]) when f does not
    # depend on the gains (the paper's law).
    rate, out = law.updfcn, law.outfcn
    half = Ts / 2.0
    last = [None, None]  # (key, gains): output and update share a sample

    def current(t, z, signals, params):
        key = (t, z.tobytes(), signals.tobytes(), id(params))
        if key != last[0]:
            last[:] = key, z + half * rate(t, z, signals, params)
        return last[1]

    def updfcn(t, z, signals, params):
        gains = current(t, z, signals, params)
        return gains + half * rate(t, gains, signals, params)

    def outfcn(t, z, signals, params):
        return out(t, current(t, z, signals, params), signals, params)

    return updfcn, outfcn


_RULES = {"euler": _euler, "trapezoidal": _trapezoidal}


class _SampledUpdate:
    """A sampled law's update, with the law's declarations.

    `mrac_control.gain_layout`, `mrac_control.initial_state` and
    `mrac_control.block_info` read ``gain_flags``, ``initial_state`` and
    ``info``, as from a kernel block.
    """

    def __init__(self, update, gain_flags, initial_state, info):
        self.update = update
        self.gain_flags = tuple(gain_flags)
        self.initial_state = tuple(initial_state)
        self.info = dict(info)

    def __call__(self, t, x, u, params):
        return self.update(t, x, u, params)


def discretize_law(law, dt, rule=None, **kwargs):
    """Turn a continuous adaptive law into a sampled (discrete) one.

    With the law's gain rate :math:`f` (its update function) and the
    inputs :math:`v[k]` sampled at :math:`t_k = k T_s`:

    .. math::

        \\text{euler:} \\quad K[k+1] &= K[k] + T_s f(t_k, K[k], v[k]),
            \\quad u[k] = g(t_k, K[k], v[k]) \\\\
        \\text{trapezoidal:} \\quad \\bar K[k] &= z[k] + \\tfrac{T_s}{2}
            f(t_k, z[k], v[k]), \\quad z[k+1] = \\bar K[k] +
            \\tfrac{T_s}{2} f(t_k, \\bar K[k], v[k]), \\quad
            u[k] = g(t_k, \\bar K[k], v[k])

    where :math:`g` is the law's output function. For the paper's law
    the rate does not depend on the gains, and the trapezoidal rule is
    exactly :math:`\\bar K[k+1] = \\bar K[k] + \\tfrac{T_s}{2}(f[k] +
    f[k+1])` (the Tustin integrator, as in ``control.sample_system(...,
    method='tustin')``); its states hold the gains half a step behind
    (:math:`z[k] = \\bar K[k] - \\tfrac{T_s}{2} f[k]`). For a rate that
    depends on the gains (robust modifications) both half steps use the
    latest gains, which keeps the rule explicit.

    Parameters
    ----------
    law : control.NonlinearIOSystem
        A continuous-time law with states (e.g. from `adaptive_law`).
    dt : float or None
        Sample time Ts > 0. None (or 0, python-control's continuous time)
        returns `law` unchanged.
    rule : str, optional
        A key of `DISCRETIZATIONS`; default ``'euler'``.
    **kwargs
        Passed on to `control.nlsys`; default: the law's name, signal
        names and params.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time block with ``dt = Ts``; its gains and initial
        state are `law`'s (`gain_layout`, `initial_state`), and its
        `block_info` is the law's with ``sampling``, ``{'dt': Ts,
        'rule': rule}``.

    Raises
    ------
    ValueError
        If `dt` is not a sample time > 0, `rule` is unknown or given
        without `dt`, or `law` is already discrete or has no states.
    TypeError
        If `law` is not a `control.NonlinearIOSystem`.
    """
    check_system_keywords(kwargs, discretize_law)
    Ts = as_sample_time(dt, "dt")
    if Ts is None:
        if rule is not None:
            raise ValueError(f"discretization: needs a sample time dt, got "
                             f"rule {rule!r} with dt={dt!r}")
        return law
    rule = "euler" if rule is None else rule
    if not isinstance(rule, str):
        raise TypeError(f"discretization: expected a name, got "
                        f"{type(rule).__name__}")
    make = lookup(_RULES, rule, "discretization")
    if not isinstance(law, ct.NonlinearIOSystem):
        raise TypeError(f"law: expected a control.NonlinearIOSystem, got "
                        f"{type(law).__name__}")
    if not ct.isctime(law, strict=True):
        raise ValueError(f"law: must be continuous-time, got dt={law.dt}")
    if law.nstates == 0:
        raise ValueError("law: has no states to discretise; use "
                         "sample_static for a static block")
    updfcn, outfcn = make(law, Ts)
    updfcn = _SampledUpdate(updfcn, gain_layout(law), initial_state(law),
                            {**block_info(law),
                             "sampling": {"dt": Ts, "rule": rule}})
    kwargs.setdefault("name", law.name)
    kwargs.setdefault("inputs", list(law.input_labels))
    kwargs.setdefault("outputs", list(law.output_labels))
    kwargs.setdefault("states", list(law.state_labels))
    kwargs.setdefault("params", dict(law.params))
    return ct.nlsys(updfcn, outfcn, dt=Ts, **kwargs)


def sample_static(block, dt):
    """Return a static block relabelled with a sample time.

    Parameters
    ----------
    block : control.NonlinearIOSystem or control.StateSpace
        A block without states (a gain or a memoryless function).
    dt : float
        Sample time Ts > 0.

    Returns
    -------
    control.InputOutputSystem
        The same map with ``dt = Ts``, same name, signals and params (a
        kernel block also its `block_info`).

    Raises
    ------
    ValueError
        If `block` has states or `dt` is not > 0.
    """
    Ts = as_sample_time(dt, "dt", allow_continuous=False)
    if not isinstance(block, (ct.NonlinearIOSystem, ct.StateSpace)):
        raise TypeError(f"block: expected a control.NonlinearIOSystem or "
                        f"StateSpace, got {type(block).__name__}")
    if block.nstates:
        raise ValueError(f"block: {block.name!r} has {block.nstates} states;"
                         f" discretise it instead")
    names = {"name": block.name, "inputs": list(block.input_labels),
             "outputs": list(block.output_labels)}
    if isinstance(block, ct.StateSpace):
        D = np.asarray(block.D, dtype=float)
        sampled = ct.ss(np.zeros((0, 0)), np.zeros((0, D.shape[1])),
                        np.zeros((D.shape[0], 0)), D, dt=Ts, **names)
    else:
        sampled = ct.nlsys(None, block.outfcn, dt=Ts,
                           params=dict(block.params), **names)
    return sampled


def discretize(block, dt, rule=None):
    """Return the sampled version of any block of a controller.

    A block that already runs at `dt` is returned as is; a law with
    states (a `control.NonlinearIOSystem`) goes through
    `discretize_law`; a linear block with states (a reference model)
    through `control.sample_system` (zero-order hold, exact); a static
    block through `sample_static`.

    Parameters
    ----------
    block : control.InputOutputSystem
    dt : float
        Sample time Ts > 0.
    rule : str, optional
        Rule of `discretize_law` (default ``'euler'``).

    Returns
    -------
    control.InputOutputSystem
        A block with ``dt = Ts`` (or python-control's ``dt = None`` for a
        static gain).

    Raises
    ------
    ValueError
        If `block` is discrete at another sample time.
    """
    Ts = as_sample_time(dt, "dt", allow_continuous=False)
    if block.dt == Ts or (block.dt in (None, True) and block.nstates == 0):
        return block
    if block.dt not in (0, None):
        raise ValueError(f"block: {block.name!r} is sampled at dt="
                         f"{block.dt}, not {Ts}")
    if block.nstates == 0:
        return sample_static(block, Ts)
    if isinstance(block, ct.StateSpace):
        return ct.sample_system(block, Ts, method="zoh", name=block.name)
    return discretize_law(block, Ts, rule)
