"""Sampled-data loops: a continuous plant, a discrete controller.

python-control cannot join systems of different time bases in one
`control.interconnect`. `sampled_system` joins them by signal name (as
`control.interconnect` does) into a `SampledSystem`, and
`mrac_control.simulate` runs it: at each sample :math:`t_k = k T_s` the
controller reads the plant's outputs (delayed and quantised as asked),
computes its outputs and next state, and the commands are held
(zero-order hold) while `scipy.integrate.solve_ivp` integrates the plant
to the next sample.
"""

import math
import numbers
import time as _time

import numpy as np

from ._sampling import (_check_systems, _delays, _Loop, _quantizer,
                        _warn_swallowed, _Wiring)
from ._watch import fastest_state, stop_error
from .._validation import as_sample_time, as_vector
from .guards import DEFAULT_MAX_WALL_TIME, gain_bound_value
from ..blocks.gains import gain_layout
from .inputs import as_initial_state, as_inputs, as_timepts, input_function

__all__ = ["sampled_system", "SampledSystem", "DEFAULT_SAMPLED_STATE_BOUND"]

#: Bound on every state of a sampled loop with ``Guards(state_bound=
#: 'auto')``: the states are checked at the samples only, so a state that
#: explodes between two samples is caught here, not by the solver.
DEFAULT_SAMPLED_STATE_BOUND = 1e8


class SampledSystem:
    """A continuous plant and a discrete controller joined by name.

    Built and checked by `sampled_system`; run by
    `mrac_control.simulate`. The parameters are its attributes.

    Parameters
    ----------
    plant : control.InputOutputSystem
        The continuous-time plant.
    controller : control.InputOutputSystem
        The discrete-time controller (or a static block).
    sample_time : float
        The controller's sample period (s).
    delay : ndarray
        Delay in samples of each measured signal, in `measured` order.
    quantization : ndarray
        Quantisation step of each measured signal then each command
        (0: none), in ``measured + commands`` order.
    name : str
        The loop's name (the response's ``sysname``).

    Attributes
    ----------
    measured : list of str
        Controller inputs that are plant outputs (read at the samples).
    commands : list of str
        Controller outputs that are plant inputs (held between samples).
    input_labels : list of str
        The exogenous inputs: plant inputs that are not commands, then
        controller inputs that are not measured (the ``inputs`` of
        `mrac_control.simulate`, in this order).
    output_labels, state_labels : list of str
        Plant outputs then controller outputs; plant states then
        controller states (the response's labels).
    ninputs, noutputs, nstates : int
        Their numbers.

    Examples
    --------
    >>> plant = ct.ss(0, 1, 1, 0, inputs='u', outputs='y', name='p')
    >>> gain = ct.ss([], [], [], -2.0, inputs='y', outputs='u', dt=0.1)
    >>> loop = mc.sampled_system(plant, gain)
    >>> loop.commands, loop.measured, loop.sample_time
    (['u'], ['y'], 0.1)
    """

    def __init__(self, plant, controller, sample_time, delay, quantization,
                 name):
        self.plant, self.controller = plant, controller
        self.sample_time, self.name = sample_time, name
        self.wiring = _Wiring(plant, controller)
        self.delay = _delays(delay, self.wiring.measured)
        self.quantization = _quantizer(
            quantization, self.wiring.measured + self.wiring.commands)
        self.measured = list(self.wiring.measured)
        self.commands = list(self.wiring.commands)
        self.input_labels = list(self.wiring.exogenous)
        self.output_labels = [*plant.output_labels, *controller.output_labels]
        self.state_labels = [*plant.state_labels, *controller.state_labels]
        self.ninputs = len(self.input_labels)
        self.noutputs = len(self.output_labels)
        self.nstates = len(self.state_labels)

    def __repr__(self):
        return (f"<SampledSystem {self.name}: {self.plant.name} under "
                f"{self.controller.name} every {self.sample_time:g} s>")


def sampled_system(plant, controller, *, sample_time=None, delay=0.0,
                   quantization=None, name=None):
    """Join a continuous plant and a discrete controller through a hold.

    Signals are connected by name, as `control.interconnect` does:
    controller inputs that are plant outputs are measured at the samples;
    controller outputs that are plant inputs are commands, held between
    samples. Run the loop with `mrac_control.simulate`: at each sample
    :math:`t_k = k T_s` the controller reads the measured signals at
    :math:`t_k - d T_s` (from the left, i.e. with the command held before
    :math:`t_k`), quantised; it computes its outputs :math:`y_c[k]` and
    next state; the commands (quantised) are held until
    :math:`t_{k+1}` while the plant is integrated by
    `scipy.integrate.solve_ivp`:

    .. math::

        v[k] &= q\\big(y(t_k - d T_s)\\big), \\quad
        y_c[k] = g(t_k, z[k], v[k]), \\quad
        z[k+1] = f(t_k, z[k], v[k]) \\\\
        \\dot x(t) &= f_p\\big(t, x, (q(y_c[k]), w(t))\\big),
        \\qquad t_k \\le t < t_{k+1}

    with :math:`q(s) = h\\, \\mathrm{round}(s / h)` (step h) and
    :math:`w` the exogenous inputs. Before t = 0 the plant rests at its
    initial state with zero commands, so an early delayed measurement
    reads :math:`y(0)`.

    Parameters
    ----------
    plant : control.InputOutputSystem
        Continuous-time plant (``dt = 0``), e.g. a robot.
    controller : control.InputOutputSystem
        Discrete-time controller: ``dt`` is its sample period (or
        ``True``, any period), or a static block.
    sample_time : float, optional
        The sample period :math:`T_s` > 0 (s). Default the controller's
        ``dt``; needed when that is ``True`` or the block is static.
    delay : float or dict, optional
        Measurement delay in samples, >= 0, whole or fractional, of every
        measured signal, or ``{signal name: samples}`` for some of them
        (the others: none). Default 0.
    quantization : float or dict, optional
        Quantisation step > 0 of every measured signal and command, or
        ``{signal name: step}`` for some of them. Default none. A step
        larger than the largest magnitude its signal reached over a run
        (the signal was read as 0 or +-step throughout) gives a
        `RuntimeWarning` naming the signal when the run ends.
    name : str, optional
        The loop's name; default ``'<plant>+<controller>'``.

    Returns
    -------
    SampledSystem
        The checked loop: its plant, controller, sample time, delays and
        quantisation steps, and the wiring by name (`SampledSystem`).

    Raises
    ------
    TypeError
        If `plant` or `controller` is not a python-control system.
    ValueError
        If the plant is discrete or the controller continuous with states
        (or sampled at another period than `sample_time`), `sample_time`
        is not > 0 or missing, a delay is negative, a quantisation step is
        not > 0, a dict names a signal that is not measured (delay) or
        neither measured nor a command (quantization), or no controller
        output drives the plant; the message names the argument.

    Examples
    --------
    >>> plant = ct.ss(0, 1, 1, 0, inputs='u', outputs='y', name='p')
    >>> gain = ct.ss([], [], [], -2.0, inputs='y', outputs='u', dt=0.1)
    >>> loop = mc.sampled_system(plant, gain, delay=1)
    >>> resp = mc.simulate(loop, np.linspace(0, 1, 11), 0.0, [1.0])
    >>> resp.samples.inputs[0, :3].round(3).tolist()    # read a sample late
    [1.0, 1.0, 0.8]
    """
    _check_systems(plant, controller)
    if sample_time is None:
        dt = controller.dt
        if (dt is True or dt is None or isinstance(dt, bool)
                or not isinstance(dt, numbers.Real) or dt <= 0):
            raise ValueError(f"sample_time: needed, the controller "
                             f"{controller.name!r} has dt={dt!r} (no sample "
                             f"period of its own)")
        sample_time = float(dt)
    Ts = as_sample_time(sample_time, "sample_time", allow_continuous=False)
    _check_systems(plant, controller, Ts)
    name = f"{plant.name}+{controller.name}" if name is None else name
    if not isinstance(name, str):
        raise TypeError(f"name: expected a str, got {type(name).__name__}")
    return SampledSystem(plant, controller, Ts, delay, quantization, name)


def _split_state(system, initial_state):
    """Plant and controller initial states (each block's own if not given)."""
    plant, controller = system.plant, system.controller
    if initial_state is None or isinstance(initial_state, dict):
        given = dict(initial_state or {})
        unknown = sorted(set(given) - {"plant", "controller"})
        if unknown:
            raise ValueError(f"initial_state: keys {unknown} unknown; a "
                             f"sampled loop's are 'plant' and 'controller'")
        parts = []
        for key, sys in (("plant", plant), ("controller", controller)):
            parts.append(as_initial_state(given.get(key), sys,
                                          f"initial_state[{key!r}]"))
        return parts
    x0 = as_initial_state(initial_state, system)
    return x0[:plant.nstates], x0[plant.nstates:]


def _exogenous(inputs, system, timepts):
    """The exogenous inputs as a function of time."""
    n = system.ninputs
    if callable(inputs):
        def value(t):
            return as_vector(inputs(t), "inputs", n)
        value(0.0)
        return value
    try:
        table = as_inputs(inputs, n, timepts, vector=True)
    except TypeError:
        raise TypeError(f"inputs: expected numbers or a function of time, "
                        f"got {type(inputs).__name__}") from None
    return input_function(timepts, table)


def _limits(system, guards, z0):
    """State limits and controller-output limits of a run."""
    plant, controller = system.plant, system.controller
    state_bound = guards.state_bound
    if isinstance(state_bound, str):
        state_bound = DEFAULT_SAMPLED_STATE_BOUND
    limits = np.full(system.nstates, np.inf if state_bound is None
                     else float(state_bound))
    gains = np.flatnonzero(gain_layout(controller))
    gain_limit = gain_bound_value(guards.gain_bound, z0[gains])
    if gain_limit is not None:
        limits[plant.nstates + gains] = gain_limit
    out_limits = np.full(controller.noutputs, np.inf)
    c_out = list(controller.output_labels)
    for label, bound in (guards.bounds or {}).items():
        states = [k for k, s in enumerate(system.state_labels) if s == label]
        if label in c_out:
            out_limits[c_out.index(label)] = bound
        elif states:
            limits[states] = bound
        else:
            raise ValueError(
                f"bounds: no state or controller output named {label!r} (a "
                f"sampled loop checks its states and the controller's "
                f"outputs at the samples); states are "
                f"{system.state_labels}, controller outputs {c_out}")
    return limits, out_limits


def _output_diverged(k, t, yc, labels, limits):
    """A DivergenceError if a controller output is beyond its bound."""
    bad = np.flatnonzero(~(np.abs(yc) <= limits))
    if not bad.size:
        return None
    i = int(bad[0])
    return stop_error("bound" if np.isfinite(yc[i]) else "nonfinite",
                      time=t, signal=labels[i], value=yc[i],
                      bound=float(limits[i]),
                      prefix=f"simulation (sample {k})")


def _state_diverged(k, t, values, labels, limits, solution):
    """A DivergenceError if the loop's state left its bounds."""
    if not solution.success:
        i = int(np.nanargmax(np.abs(values))) if labels else 0
        return stop_error("solver", time=t, signal=labels[i] if labels
                          else "state", value=values[i] if labels else np.nan,
                          detail=solution.message)
    bad = ~np.isfinite(values) | (np.abs(values) >= limits)
    if not bad.any():
        return None
    i = int(np.flatnonzero(bad)[0])
    return stop_error("bound" if np.isfinite(values[i]) else "nonfinite",
                      time=t, signal=labels[i], value=values[i],
                      bound=float(limits[i]),
                      prefix=f"simulation (sample {k})")


def _intervals(timepts, Ts):
    """The output times of each sample interval, and the number of samples.

    A time within 1e-9 Ts of a sample instant is taken at that instant
    (it belongs to the interval the instant starts); the last time is the
    horizon and closes the last interval.
    """
    T = float(timepts[-1])
    nsamples = math.ceil(T / Ts - 1e-9)
    starts = Ts * np.arange(nsamples)
    index = np.searchsorted(starts, timepts + 1e-9 * Ts, side="right") - 1
    index = np.clip(index, 0, nsamples - 1)
    times = np.maximum(timepts, starts[index])
    groups = [times[:-1][index[:-1] == k] for k in range(nsamples)]
    return groups, nsamples


def simulate_sampled(system, timepts, inputs, initial_state, params, guards,
                     solver):
    """Run a `SampledSystem` (the sampled mode of `mrac_control.simulate`).

    `guards` is a checked `Guards`, `solver` the keywords of `solve_ivp`.
    """
    Ts = system.sample_time
    timepts = as_timepts(timepts)
    if timepts[0] != 0:
        raise ValueError(f"timepts: a sampled loop starts at its first "
                         f"sample, t = 0; got timepts[0] = {timepts[0]:g}")
    T = float(timepts[-1])
    if Ts > T:
        raise ValueError(f"sample_time: must not exceed the horizon "
                         f"timepts[-1] = {T:g}, got {Ts:g}")
    delays = system.delay
    if delays.max(initial=0) * Ts >= T:
        raise ValueError(f"delay: {delays.max()} samples = "
                         f"{delays.max() * Ts:g} s is not shorter than the "
                         f"horizon timepts[-1] = {T:g}")
    if not isinstance(guards.max_steps, str) and guards.max_steps is not None:
        raise ValueError("guards: max_steps is not a guard of a sampled loop "
                         "(each sample's integration is short; bound the "
                         "commands or states instead)")
    plant, controller, wiring = system.plant, system.controller, system.wiring
    x, z = _split_state(system, initial_state)
    limits, out_limits = _limits(system, guards, z)
    wall = guards.max_wall_time
    wall = DEFAULT_MAX_WALL_TIME if isinstance(wall, str) else wall
    groups, nsamples = _intervals(timepts, Ts)
    loop = _Loop(plant, controller, wiring,
                 _exogenous(inputs, system, timepts), system.quantization,
                 delays, Ts, params, solver)
    loop.start(x)
    c_out = list(controller.output_labels)
    command, error = np.zeros(len(wiring.commands)), None
    clock = _time.perf_counter()
    for k in range(nsamples):
        yc, command, z_next = loop.control(k, x, z, command)
        error = _output_diverged(k, k * Ts, yc, c_out, out_limits)
        if error is not None:
            break
        t1 = min((k + 1) * Ts, T)
        x_before = x
        x, solution = loop.hold(k, t1, x, z, yc, command, groups[k],
                                k == nsamples - 1)
        values = np.concatenate([x, z_next])
        error = _state_diverged(k, t1, values, system.state_labels, limits,
                                solution)
        if error is None and wall is not None and (
                _time.perf_counter() - clock > wall):
            before = np.concatenate([x_before, z])
            i = fastest_state(values, (values - before) / (t1 - k * Ts))
            error = stop_error("wall_time", time=t1,
                               signal=system.state_labels[i],
                               value=values[i],
                               budget=f"{wall:g} s of wall-clock time")
        if error is not None:
            break
        z = z_next
    _warn_swallowed(np.concatenate([loop.q_meas, loop.q_cmd]), loop.peaks,
                    wiring.measured + wiring.commands)
    response = loop.record.responses(plant, controller, wiring, error,
                                     system.name)
    if error is not None and guards.on_divergence == "raise":
        raise error
    return response
