"""Sampled-data simulation: a continuous plant, a discrete controller.

python-control cannot join systems of different time bases in one
`control.interconnect`. `sampled_response` closes the loop itself: at
each sample :math:`t_k = k T_s` the controller reads the plant's
outputs (delayed and quantised as asked), computes its outputs and
next state, and the commands are held (zero-order hold) while
`scipy.integrate.solve_ivp` integrates the plant to the next sample.
Signals are connected by name, as `control.interconnect` does.
"""

import math

import numpy as np

from ._sampling import (_check_systems, _command_diverged, _delays,
                        _diverged, _exogenous, _Loop, _quantizer,
                        _warn_swallowed, _Wiring)
from .._validation import as_positive_scalar, as_sample_time, as_vector
from .guards import ON_DIVERGENCE, gain_bound_value
from ..blocks.gains import gain_layout

__all__ = ["sampled_response"]


def sampled_response(plant, controller, T, Ts, U=None, X0=None, Z0=None, *,
                     delay=0.0, quantization=None, output_dt=None,
                     method="RK45", rtol=1e-8, atol=1e-10, params=None,
                     state_bound=1e8, command_bound=None,
                     gain_bound="auto", on_divergence="raise"):
    """Simulate a continuous plant under a sampled controller.

    At each sample :math:`t_k = k T_s < T` the controller reads the
    plant outputs it has inputs for, measured at :math:`t_k - d T_s`
    (from the left, i.e. with the command held before :math:`t_k`),
    quantised; it computes its outputs :math:`y_c[k]` and next state;
    the commands (its outputs that are plant inputs, quantised) are held
    until :math:`t_{k+1}` while the plant is integrated by
    `scipy.integrate.solve_ivp`:

    .. math::

        v[k] &= q\\big(y(t_k - d T_s)\\big), \\quad
        y_c[k] = g(t_k, z[k], v[k]), \\quad
        z[k+1] = f(t_k, z[k], v[k]) \\\\
        \\dot x(t) &= f_p\\big(t, x, (q(y_c[k]), w(t))\\big),
        \\qquad t_k \\le t < t_{k+1}

    with :math:`q(s) = h\\, \\mathrm{round}(s / h)` (step h) and
    :math:`w` the exogenous inputs. Before t = 0 the plant rests at
    `X0` with zero commands, so an early delayed measurement reads
    :math:`y(0)`.

    Parameters
    ----------
    plant : control.InputOutputSystem
        Continuous-time plant (``dt = 0``), e.g. a robot.
    controller : control.InputOutputSystem
        Discrete-time controller with ``dt = Ts`` (or ``True``), or a
        static block. Connected by name: controller inputs that are plant
        outputs are measured; controller outputs that are plant inputs
        are commands.
    T : float
        Horizon > 0.
    Ts : float
        Sample time, 0 < Ts <= T.
    U : array_like or callable, optional
        Exogenous inputs (plant inputs that are not commands, then
        controller inputs that are not measured, in
        ``response.input_labels`` order): a constant vector or a
        function of time. Default zeros.
    X0, Z0 : array_like, optional
        Initial plant and controller states. Default zeros.
    delay : float or dict, optional
        Measurement delay in samples, >= 0, whole or fractional, of every
        measured signal, or ``{signal name: samples}`` for some of them
        (the others: none). The delay in seconds ``delay * Ts`` must be
        shorter than T.
    quantization : float or dict, optional
        Quantisation step > 0 of every measured signal and command, or
        ``{signal name: step}`` for some of them. Default none. A step
        larger than the largest magnitude its signal reached over the
        run (the signal was read as 0 or +-step throughout) gives a
        `RuntimeWarning` naming the signal: a step cannot be checked
        before the run, as the signal's size is not known until then.
    output_dt : float, optional
        Spacing of the fine grid of continuous signals; default Ts / 10
        (at least one point per sample).
    method, rtol, atol : optional
        `solve_ivp` method and tolerances (defaults RK45, 1e-8, 1e-10).
    params : dict, optional
        Parameters passed to both systems' functions.
    state_bound : float, optional
        A state beyond this magnitude counts as divergence (default
        1e8).
    command_bound : float, optional
        A command beyond this magnitude counts as divergence too
        (default None: no bound). Exploding commands make the plant
        stiff, so a bound ends such runs early.
    gain_bound : 'auto', float or None, optional
        Bound on the controller's adaptive gains (`gain_layout`), as in
        `guarded_response`: default ``'auto'``,
        `mrac_control.sim.guards.default_gain_bound` of their values in
        `Z0`; None: unbounded.
    on_divergence : {'raise', 'flag'}, optional
        Raise `DivergenceError` (default), or return the response up to
        the divergence, whose ``diverged`` is True.

    Returns
    -------
    SimulationResponse
        On the fine grid: outputs = plant outputs (continuous) then
        controller outputs (held); states = plant states then controller
        states (held); inputs = the exogenous inputs. Its ``samples``
        is a `control.TimeResponseData` at the samples:
        inputs = what the controller read, outputs = what it wrote
        (commands after quantisation), states = its state at each
        sample. ``diverged`` and ``divergence`` as in
        `mrac_control.guarded_response`.

    Raises
    ------
    ValueError
        If the plant is discrete or the controller continuous with
        states (or at another sample time), Ts <= 0 or Ts > T, the delay
        is negative or not shorter than T, a quantisation step is <= 0
        or names an unknown signal, a vector has the wrong size, or no
        controller output drives the plant.
    DivergenceError
        On divergence with ``on_divergence='raise'``.

    Warns
    -----
    RuntimeWarning
        If a quantisation step is larger than the signal it rounds.
    """
    T = as_positive_scalar(T, "T")
    Ts = as_sample_time(Ts, "Ts", allow_continuous=False)
    if Ts > T:
        raise ValueError(f"Ts: must not exceed the horizon T = {T}, got {Ts}")
    _check_systems(plant, controller, Ts)
    wiring = _Wiring(plant, controller)
    delays = _delays(delay, wiring.measured)
    if delays.max(initial=0) * Ts >= T:
        raise ValueError(f"delay: {delays.max()} samples = "
                         f"{delays.max() * Ts:g} s is not shorter than the "
                         f"horizon T = {T}")
    if on_divergence not in ON_DIVERGENCE:
        raise ValueError(f"on_divergence: expected one of {ON_DIVERGENCE}, "
                         f"got {on_divergence!r}")
    x = (np.zeros(plant.nstates) if X0 is None
         else as_vector(X0, "X0", plant.nstates))
    z = (np.zeros(controller.nstates) if Z0 is None
         else as_vector(Z0, "Z0", controller.nstates))
    if command_bound is not None:
        command_bound = as_positive_scalar(command_bound, "command_bound")
    gains = np.flatnonzero(gain_layout(controller))
    gain_bound = gain_bound_value(gain_bound, z[gains])
    output_dt = Ts / 10 if output_dt is None else as_positive_scalar(
        output_dt, "output_dt")
    loop = _Loop(plant, controller, wiring, _exogenous(U, wiring.exogenous),
                 _quantizer(quantization, wiring.measured + wiring.commands),
                 delays, Ts, params,
                 {"method": method, "rtol": rtol, "atol": atol})
    loop.start(x)
    nsub = max(1, math.ceil(Ts / output_dt - 1e-9))
    nsamples = math.ceil(T / Ts - 1e-9)
    command, error = np.zeros(len(wiring.commands)), None
    for k in range(nsamples):
        yc, command, z_next = loop.control(k, x, z, command)
        error = _command_diverged(k, k * Ts, command, wiring.commands,
                                  command_bound)
        if error is not None:
            break
        t1 = min((k + 1) * Ts, T)
        x, solution = loop.hold(k, t1, x, z, yc, command, nsub,
                                k == nsamples - 1)
        error = _diverged(k, t1, x, z_next, plant, controller, state_bound,
                          solution, (gains, gain_bound))
        if error is not None:
            break
        z = z_next
    _warn_swallowed(np.concatenate([loop.q_meas, loop.q_cmd]), loop.peaks,
                    wiring.measured + wiring.commands)
    response = loop.record.responses(plant, controller, wiring, error)
    if error is not None and on_divergence == "raise":
        raise error
    return response
