"""Parts of the sampled-data loop of `mrac_control.sampled_system`.

Signal wiring between plant and controller, quantisation, delayed
measurements, recording, and `_Loop`'s two steps per sample: the
controller's, then the plant's under the held command.
"""

import math
import warnings
from collections import deque

import control as ct
import numpy as np
from scipy.integrate import solve_ivp

from .._validation import as_positive_scalar, check_continuous, check_discrete
from ._watch import start_step
from .results import SimulationResponse

__all__ = []


class _Wiring:
    """Which signals go from the plant to the controller and back."""

    def __init__(self, plant, controller):
        p_in, p_out = list(plant.input_labels), list(plant.output_labels)
        c_in, c_out = list(controller.input_labels), list(controller.output_labels)
        clash = sorted(set(p_out) & set(c_out))
        if clash:
            raise ValueError(f"controller: outputs {clash} are also outputs "
                             f"of the plant; rename one side")
        self.commands = [s for s in c_out if s in p_in]
        if not self.commands:
            raise ValueError("controller: none of its outputs is a plant "
                             f"input; plant inputs are {p_in}")
        self.measured = [s for s in c_in if s in p_out]
        self.exogenous = [s for s in p_in if s not in self.commands]
        self.exogenous += [s for s in c_in if s not in p_out
                           and s not in self.exogenous]
        exo = {s: i for i, s in enumerate(self.exogenous)}
        # plant input vector = commands (from controller outputs) + exogenous
        self.p_cmd = np.array([p_in.index(s) for s in self.commands], int)
        self.c_cmd = np.array([c_out.index(s) for s in self.commands], int)
        self.p_exo = np.array([i for i, s in enumerate(p_in) if s in exo], int)
        self.p_exo_src = np.array([exo[s] for s in p_in if s in exo], int)
        # controller input vector = measurements + exogenous
        self.c_meas = np.array([c_in.index(s) for s in self.measured], int)
        self.p_meas = np.array([p_out.index(s) for s in self.measured], int)
        self.c_exo = np.array([i for i, s in enumerate(c_in) if s in exo], int)
        self.c_exo_src = np.array([exo[s] for s in c_in if s in exo], int)
        self.nu, self.nv = len(p_in), len(c_in)

    def plant_input(self, command, exo):
        u = np.empty(self.nu)
        u[self.p_cmd] = command
        u[self.p_exo] = exo[self.p_exo_src]
        return u

    def controller_input(self, measured, exo):
        v = np.empty(self.nv)
        v[self.c_meas] = measured
        v[self.c_exo] = exo[self.c_exo_src]
        return v


def _quantizer(quantization, labels):
    """Return per-signal quantisation steps (0: none) for `labels`."""
    steps = np.zeros(len(labels))
    if quantization is None:
        return steps
    if not isinstance(quantization, dict):
        return steps + as_positive_scalar(quantization, "quantization")
    unknown = sorted(set(quantization) - set(labels))
    if unknown:
        raise ValueError(f"quantization: {unknown} are neither measured "
                         f"signals nor commands; those are {labels}")
    for name, step in quantization.items():
        steps[labels.index(name)] = as_positive_scalar(
            step, f"quantization[{name!r}]")
    return steps


def _warn_swallowed(steps, peaks, labels):
    """Warn of each quantisation step larger than the signal it rounds.

    A signal whose largest magnitude over the run is below its step
    (and not 0) is rounded to 0 or +-step throughout: the controller
    read almost nothing of it (a 100 m step on a 4 m circle leaves the
    robot's measured position at 0, and a step of 100 on the commands
    keeps the robot still).
    """
    for label, step, peak in zip(labels, steps, peaks):
        if 0 < peak < step:
            warnings.warn(f"quantization: the step {step:g} of {label!r} is "
                          f"larger than the signal it rounds (|{label}| <= "
                          f"{peak:.3g} over the run), which was read as 0 or "
                          f"+-{step:g}; use a step below the signal's size",
                          RuntimeWarning, stacklevel=3)


def _quantize(values, steps):
    return np.where(steps > 0, steps * np.round(values / np.where(
        steps > 0, steps, 1.0)), values)


def _delays(delay, labels):
    """Return the delay in samples (>= 0) of each measured signal."""
    if not isinstance(delay, dict):
        return np.full(len(labels), as_positive_scalar(delay, "delay",
                                                       allow_zero=True))
    unknown = sorted(set(delay) - set(labels))
    if unknown:
        raise ValueError(f"delay: {unknown} are not measured signals; "
                         f"those are {labels}")
    return np.array([as_positive_scalar(delay.get(name, 0.0),
                                        f"delay[{name!r}]", allow_zero=True)
                     for name in labels])


class _History:
    """Plant solutions of past intervals, to read delayed outputs."""

    def __init__(self, plant, x0, wiring, exo, delays, Ts):
        self.plant, self.wiring, self.exo, self.Ts = plant, wiring, exo, Ts
        self.groups = [(d, np.flatnonzero(delays == d)) for d in np.unique(delays)]
        self.keep = deque(maxlen=int(math.ceil(delays.max(initial=0))) + 2)
        self.rest = plant.output(0.0, x0, wiring.plant_input(
            np.zeros(len(wiring.commands)), exo(0.0)))[wiring.p_meas]

    def add(self, k, solution, command):
        self.keep.append((k, solution, command))

    def measure(self, k, x_now, command_before):
        """Measured signals at t_k, each read ``delay`` samples late."""
        measured = np.empty(len(self.wiring.measured))
        for delay, members in self.groups:
            measured[members] = self._outputs(k, delay, x_now,
                                              command_before)[members]
        return measured

    def _outputs(self, k, delay, x_now, command_before):
        """Plant outputs at t_k - delay Ts, from the left."""
        tau = (k - delay) * self.Ts
        if tau <= 1e-12 * self.Ts:
            return self.rest
        if delay == 0:
            x, command = x_now, command_before
        else:
            m = math.ceil(k - delay - 1e-9) - 1  # interval (t_m, t_m+1]
            entry = next(e for e in self.keep if e[0] == m)
            x, command = entry[1].sol(tau), entry[2]
        return self.plant.output(tau, x, self.wiring.plant_input(
            command, self.exo(tau)))[self.wiring.p_meas]


class _Recorder:
    """Signals on the fine grid and at the samples."""

    def __init__(self):
        self.fine = {"t": [], "x": [], "y": [], "u": [], "z": [], "yc": []}
        self.samples = {"t": [], "v": [], "yc": [], "z": []}

    def sample(self, t, v, yc, z):
        for key, value in zip(("t", "v", "yc", "z"), (t, v, yc, z)):
            self.samples[key].append(value)

    def interval(self, times, states, outputs, inputs, z, yc):
        n = len(times)
        self.fine["t"].append(times)
        self.fine["x"].append(states)
        self.fine["y"].append(outputs)
        self.fine["u"].append(inputs)
        self.fine["z"].append(np.repeat(np.asarray(z)[:, None], n, axis=1))
        self.fine["yc"].append(np.repeat(np.asarray(yc)[:, None], n, axis=1))

    def responses(self, plant, controller, wiring, divergence, name):
        rows = {"x": plant.nstates, "y": plant.noutputs,
                "u": len(wiring.exogenous), "z": controller.nstates,
                "yc": controller.noutputs}
        # no interval recorded (the first failed): empty, of their sizes
        fine = {key: np.concatenate(value, axis=-1) if value else
                np.zeros(0) if key == "t" else np.zeros((rows[key], 0))
                for key, value in self.fine.items()}
        count = len(self.samples["t"])
        samples = {key: np.array(value).reshape(count, -1).T
                   for key, value in self.samples.items() if key != "t"}
        at_samples = ct.TimeResponseData(
            np.array(self.samples["t"]), samples["yc"], samples["z"],
            samples["v"],
            output_labels=list(controller.output_labels),
            state_labels=list(controller.state_labels),
            input_labels=list(controller.input_labels), issiso=False,
            sysname=controller.name)
        return SimulationResponse(
            fine["t"], np.vstack([fine["y"], fine["yc"]]),
            np.vstack([fine["x"], fine["z"]]), fine["u"],
            output_labels=[*plant.output_labels, *controller.output_labels],
            state_labels=[*plant.state_labels, *controller.state_labels],
            input_labels=list(wiring.exogenous), issiso=False,
            sysname=name, engine="python",
            divergence=divergence, samples=at_samples)


def _fine_signals(plant, wiring, exo, command, times, states, params):
    """Times, states, plant outputs and exogenous inputs, fine grid."""
    exogenous = np.array([exo(t) for t in times]).reshape(len(times), -1)
    outputs = np.array([
        plant.output(t, s, wiring.plant_input(command, w), params)
        for t, s, w in zip(times, states.T, exogenous)])
    return (times, states, outputs.reshape(len(times), -1).T,
            exogenous.T)


def _check_systems(plant, controller, Ts=None):
    """Check the two systems' types and time bases (with `Ts`, the
    controller's too)."""
    for name, sys in (("plant", plant), ("controller", controller)):
        if not isinstance(sys, ct.InputOutputSystem):
            raise TypeError(f"{name}: expected a control IO system, got "
                            f"{type(sys).__name__}")
    check_continuous(plant, "plant")
    if Ts is not None:
        check_discrete(controller, "controller", Ts)


class _Loop:
    """The two steps of each sample, with what they share."""

    def __init__(self, plant, controller, wiring, exo, steps, delays, Ts,
                 params, solver):
        self.plant, self.controller, self.wiring = plant, controller, wiring
        self.exo, self.params, self.solver, self.Ts = exo, params, solver, Ts
        nm = len(wiring.measured)
        self.q_meas, self.q_cmd = steps[:nm], steps[nm:]
        self.quantized = bool(np.any(steps > 0))
        self.peaks = np.zeros(len(steps))  # largest |value| before rounding
        self.dense = bool(delays.any())
        self.delays = delays
        self.record = _Recorder()

    def start(self, x0):
        self.history = _History(self.plant, x0, self.wiring, self.exo,
                                self.delays, self.Ts)

    def control(self, k, x, z, command_before):
        """Controller at sample k: its input, output, command, next state."""
        tk, wiring = k * self.Ts, self.wiring
        measured = self.history.measure(k, x, command_before)
        v = wiring.controller_input(_quantize(measured, self.q_meas),
                                    self.exo(tk))
        yc = np.array(self.controller.output(tk, z, v, self.params), float)
        if self.quantized:
            raw = np.abs(np.concatenate([measured, yc[wiring.c_cmd]]))
            np.fmax(self.peaks, raw, out=self.peaks)
        command = _quantize(yc[wiring.c_cmd], self.q_cmd)
        yc[wiring.c_cmd] = command
        self.record.sample(tk, v, yc, z)
        z_next = (self.controller.dynamics(tk, z, v, self.params)
                  if self.controller.nstates else z)
        return yc, command, z_next

    def hold(self, k, t1, x, z, yc, command, interior, last):
        """Integrate the plant from t_k to t1 under the held command.

        `interior` are the output times in [t_k, t1); the last interval
        also records t1.
        """
        plant, wiring, exo, params = self.plant, self.wiring, self.exo, self.params
        tk = k * self.Ts

        def rhs(t, state):
            return plant.dynamics(t, state, wiring.plant_input(command, exo(t)),
                                  params)

        times = np.append(interior, t1)
        solution = solve_ivp(rhs, (tk, t1), x, t_eval=times,
                             dense_output=self.dense, **{
                                 **start_step(lambda: rhs(tk, x), tk, t1),
                                 **self.solver})
        if solution.success:
            x = solution.y[:, -1]
            self.history.add(k, solution, command)
            keep = slice(None) if last else slice(0, -1)
            if solution.t[keep].size:   # else no output time in it
                self.record.interval(*_fine_signals(
                    plant, wiring, exo, command, solution.t[keep],
                    solution.y[:, keep], params), z, yc)
        return x, solution


def fine_grid(horizon, sample_time, spacing):
    """Output times with `spacing` or finer, whole in each sample interval.

    Each interval [t_k, t_k+1) holds n = ceil(sample_time / spacing)
    evenly spaced times from t_k; the horizon ends the grid.
    """
    nsub = max(1, math.ceil(sample_time / spacing - 1e-9))
    nsamples = math.ceil(horizon / sample_time - 1e-9)
    pieces = []
    for k in range(nsamples):
        tk, t1 = k * sample_time, min((k + 1) * sample_time, horizon)
        pieces.append(np.minimum(tk + (t1 - tk) * np.arange(nsub) / nsub, t1))
    return np.concatenate(pieces + [[horizon]])
