"""A digital tracking controller stepped one sample at a time.

`TrackingController` runs the sampled controller of `sampled_loop` on a
robot: each call of `TrackingController.step` takes the measured posture
and the reference and returns the velocity commands. It calls the
blocks' own Python functions (the functions the python-control blocks
are built from), never python-control itself, so a step costs tens of
microseconds; the state (gains, reference-model state, sample count)
lives in the object and can be saved to and loaded from a JSON file.

The controller runs once per sample: each `TrackingController.step`
must come one sample time after the previous one (see its docstring
for the tolerance), and a refused call leaves the state unchanged.
"""

import json
import math
import pathlib

import control as ct
import numpy as np

from .._validation import (as_finite_scalar, as_real_list, as_sample_time,
                           as_sample_vector, as_vector)
from ..blocks.gains import block_info
from ..kernel.kernel import (kernel_of, linear_output, linear_update,
                             pack_linear)
from .control.registry import ControllerBlocks, controller_blocks
from .control.inner_loop import MEASURED_VELOCITY
from .sampled import SampledLoop, check_sample_time, digital_controller
from .scenario import Scenario

__all__ = ["TrackingController", "STATE_FORMAT", "TIME_TOLERANCE"]

#: Identifier written in every state file. Version 2 added ``time``, the
#: time of the last sample (null before the first).
STATE_FORMAT = "mrac_control.twr.TrackingController/2"
#: Earlier formats `TrackingController.load` still reads (version 1 had
#: no ``time``: the loaded controller accepts any first time).
_FORMATS_WITHOUT_TIME = ("mrac_control.twr.TrackingController/1",)
#: Tolerance on the spacing of `TrackingController.step` calls, relative
#: to the sample time: t must be within ``TIME_TOLERANCE * sample_time``
#: (plus 4 units in the last place of t) of the previous call's
#: t + sample_time.
TIME_TOLERANCE = 1e-6
#: What `TrackingController.load` turns into its one `ValueError`: a
#: missing or unreadable file, invalid JSON (or JSON nested too deep to
#: parse), and any content of the wrong type, shape or value.
_UNREADABLE = (OSError, ValueError, TypeError, KeyError, IndexError,
               AttributeError, RecursionError, OverflowError)


class _Block:
    """One sampled block as plain functions on arrays."""

    def __init__(self, block, index):
        self.name, self.nstates = block.name, block.nstates
        self.states = list(block.state_labels)
        self.inputs = np.array([index[s] for s in block.input_labels], int)
        self.outputs = np.array([index[s] for s in block.output_labels], int)
        self.params = dict(block.params)
        if isinstance(block, ct.StateSpace):
            theta = pack_linear(block)
            self.update = _linear(linear_update, theta, block.nstates)
            self.output = _linear(linear_output, theta, block.noutputs)
        else:
            self.update, self.output = block.updfcn, block.outfcn

    def fingerprint(self):
        """Outputs and next state at a fixed probe: identifies the law."""
        z = np.linspace(0.1, 0.9, self.nstates)
        v = np.linspace(-0.7, 0.6, len(self.inputs))
        values = list(self.output(0.0, z, v, self.params))
        if self.nstates:
            values += list(self.update(0.0, z, v, self.params))
        return [float(value) for value in values]


def _linear(equation, theta, size):
    """`linear_update` or `linear_output` as a block function."""
    def block_function(t, z, v, params):
        out = np.empty(size)
        equation(t, z, v, theta, out)
        return out
    return block_function


def _reads_input(block):
    """False if the block's outputs depend on its state alone."""
    if isinstance(block, ct.StateSpace):
        return bool(np.any(np.asarray(block.D) != 0))
    kernel = kernel_of(block)
    return kernel is None or kernel.feedthrough is not False


def _order(blocks, known):
    """Order the blocks so that each one's output can be computed.

    A block is ready when its inputs are known, or at once when its
    outputs read only its state (a reference model): its inputs are
    read by its update, after every output of the sample.
    """
    produced = set(known) | {s for b in blocks for s in b.output_labels}
    missing = sorted({s for b in blocks for s in b.input_labels} - produced)
    if missing:
        raise ValueError(f"source: no block produces the inputs {missing}")
    known, pending, ordered = set(known), list(blocks), []
    while pending:
        ready = [b for b in pending
                 if set(b.input_labels) <= known or not _reads_input(b)]
        if not ready:
            raise ValueError(f"source: cannot order the blocks "
                             f"{[b.name for b in pending]}; an input is "
                             f"missing or they form an algebraic loop")
        for block in ready:
            ordered.append(block)
            pending.remove(block)
            known |= set(block.output_labels)
    return ordered


class TrackingController:
    """The sampled tracking controller, stepped by the user's loop.

    The same discrete law as `simulate(..., sample_time=...)`: at sample
    k the posture error of the measured posture (eq. 13), the sampled
    law (e.g. the Euler or trapezoidal MRAC of
    `mrac_control.blocks.discrete.discretize_law`), the ZOH reference model
    and the command :math:`u_a = u_b - u_1`, :math:`r_a = r_b - u_2`.

    Headings may come wrapped, as a robot reports its yaw (Bullet, an
    IMU, odometry, ROS: in (-pi, pi]), or carry any multiple of 2 pi,
    in the measured posture and in the reference alike (a `Trajectory`
    gives its heading wrapped, a reference robot's integrated heading
    is continuous): the heading error is wrapped to (-pi, pi] before
    any law reads it (`mrac_control.twr.posture_error` with
    ``wrap=True``), so the commands, the integral states and the
    adaptive gains are those of the continuous headings whenever robot
    and reference head less than half a turn apart, and never see a
    2 pi jump. To keep the raw difference, pass a `SampledLoop` built
    with ``sampled_loop(..., wrap=False)``.

    Parameters
    ----------
    source : Scenario, ControllerBlocks or SampledLoop
        A scenario (its controller is built with `sampled_loop`), the
        continuous blocks of `controller_blocks` (their initial state
        included), or a `SampledLoop` already built.
    sample_time : float
        Sample time > 0 (s).
    controller : str, optional
        Controller name of a scenario source (default ``'mrac'``).
    discretization : str, optional
        Rule of the sampled law (default ``'euler'``).
    reference : array_like, optional
        Reference input r of the reference model (default the
        scenario's ``r``, else zeros).

    Raises
    ------
    ValueError, TypeError
        If `sample_time` is not > 0 (or, for a scenario, longer than its
        horizon), `discretization` is not a known rule, or `source` is
        none of the above.

    Notes
    -----
    `state` holds each block's state as its sampled block defines it:
    for the trapezoidal rule the gain states lag the gains in use by
    half a step (see `mrac_control.blocks.discrete.discretize_law`).

    The contract of `step`: the first call (after creation or `reset`)
    may be at any finite time; each later call must be one sample time
    after the previous one, within ``TIME_TOLERANCE * sample_time``. A
    repeated, earlier, non-finite or off-grid time, a gap of several
    samples, or a posture or reference of the wrong length or with
    non-finite entries raises an error naming the argument, and leaves the state
    unchanged. `save` and `load` carry the time of the last sample, so
    a loaded controller continues at the next one.
    """

    def __init__(self, source, sample_time, *, controller="mrac",
                 discretization=None, reference=None):
        self.sample_time = as_sample_time(sample_time, "sample_time",
                                          allow_continuous=False)
        if isinstance(source, Scenario):
            check_sample_time(self.sample_time, source.check().horizon,
                              "the scenario's horizon")
        digital, Z0, blocks = self._loop(source, controller, discretization)
        rules = {block_info(b)["sampling"]["rule"] for b in blocks
                 if "sampling" in block_info(b)}
        self.discretization = (rules.pop() if len(rules) == 1
                               else discretization or "euler")
        inputs = list(digital.input_labels)
        names = list(dict.fromkeys(
            inputs + [s for b in blocks for s in b.output_labels]))
        index = {name: i for i, name in enumerate(names)}
        self._blocks = [_Block(b, index) for b in _order(blocks, inputs)]
        self._signals = np.zeros(len(names))
        self._n_ref = sum(1 for s in inputs if s.startswith("r["))
        self._velocity = np.array([index[s] for s in MEASURED_VELOCITY
                                   if s in index], int)
        self._r = (np.zeros(self._n_ref) if reference is None
                   else as_vector(reference, "reference", self._n_ref))
        if reference is None and isinstance(source, Scenario):
            self._r = np.asarray(source.check().r[:self._n_ref], float)
        self._out = np.array([index["u_a"], index["r_a"]], int)
        self._index = index
        self._initial = self._split(blocks, Z0)
        self.reset()

    def _loop(self, source, controller, discretization):
        if isinstance(source, SampledLoop):
            if source.controller.dt != self.sample_time:
                raise ValueError(f"source: sampled at dt={source.controller.dt}"
                                 f", not sample_time={self.sample_time}")
            return source.controller, source.Z0, source.blocks
        if isinstance(source, ControllerBlocks):
            return digital_controller(source, self.sample_time, discretization)
        if isinstance(source, Scenario):
            return digital_controller(controller_blocks(controller, source),
                                      self.sample_time, discretization)
        raise TypeError(f"source: expected a Scenario, ControllerBlocks or "
                        f"SampledLoop, got {type(source).__name__}")

    @staticmethod
    def _split(blocks, Z):
        """Split a stacked controller state into one array per block."""
        states, at = {}, 0
        for block in blocks:  # the interconnect stacks them in this order
            states[block.name] = np.array(Z[at:at + block.nstates], float)
            at += block.nstates
        return states

    def reset(self):
        """Return to the initial state and forget the last sample time."""
        self._state = {name: z.copy() for name, z in self._initial.items()}
        self.samples = 0
        self._last_time = None
        self._stepped = False

    @property
    def last_time(self):
        """Time of the last sample stepped (None before the first)."""
        return self._last_time

    @property
    def state(self):
        """The state of each block with states, by block name (copies)."""
        return {b.name: self._state[b.name].copy() for b in self._blocks
                if b.nstates}

    @property
    def last_signals(self):
        """Every signal of the last step by name.

        Empty before the first step, after `reset` and after `load`.

        The controller output ``u[0], u[1]`` (so the unclipped demand
        is ``u_b - u[0]``), the deficit ``du[j]`` of a limited command,
        an inner loop's demand ``u_d, r_d`` and learned ``Lambda_u,
        Lambda_r``, and the commands ``u_a, r_a``.
        """
        if not self._stepped:
            return {}
        return {name: float(self._signals[i])
                for name, i in self._index.items()}

    @property
    def inner_loop(self):
        """True if the controller closes an inner loop on the velocities."""
        return self._velocity.size > 0

    def step(self, t, measured_posture, reference, measured_velocity=None):
        """Run one sample: read the posture, return the commands.

        Parameters
        ----------
        t : float
            Time of the sample (s): any finite number at the first call
            (after creation, `reset` or loading a file without a time),
            then the previous call's `t` plus `sample_time`, within
            ``TIME_TOLERANCE * sample_time`` (1e-6 sample_time). Pass
            the sample's nominal time (``t0 + k * sample_time``), not a
            clock reading with jitter.
        measured_posture : sequence of 3 floats
            Robot A's measured (x_a, y_a, psi_a); psi_a may be wrapped
            to (-pi, pi] or offset by any multiple of 2 pi.
        reference : sequence of 5 floats
            Reference posture and velocities (x_b, y_b, psi_b, u_b, r_b);
            psi_b likewise.
        measured_velocity : sequence of 2 floats, optional
            Robot A's measured body velocities (u, r) (wheel odometry,
            an IMU): required by, and only by, a controller with an
            inner velocity loop (a scenario's ``inner_loop``, see
            `inner_loop`).

        Returns
        -------
        (float, float)
            The commands (u_a, r_a), to hold until the next sample.

        Raises
        ------
        ValueError, TypeError
            If `t` is not a finite number, repeats or goes back from the
            previous sample, or is not one sample time after it (a gap
            of several samples is refused too: the law is not run on
            samples it did not see; to bridge missed samples call `step`
            once for each, e.g. with the last measurement, or `reset`);
            or if `measured_posture`, `reference` or `measured_velocity`
            has the wrong length or a non-finite entry, or
            `measured_velocity` is missing for an inner loop or given
            without one, or an entry's magnitude is above
            `mrac_control._validation.MAX_MEASUREMENT` (1e9: m, rad, m/s,
            rad/s). The state is then unchanged.
        """
        t = self._check_time(t)
        posture = as_sample_vector(measured_posture, "measured_posture", 3)
        reference = as_sample_vector(reference, "reference", 5)
        velocity = self._check_velocity(measured_velocity)
        sig = self._signals
        sig[0:3] = posture
        sig[3:8] = reference
        sig[8:8 + self._n_ref] = self._r
        if velocity is not None:
            sig[self._velocity] = velocity
        state = self._state
        for block in self._blocks:
            sig[block.outputs] = block.output(t, state[block.name],
                                              sig[block.inputs], block.params)
        for block in self._blocks:
            if block.nstates:
                state[block.name] = block.update(t, state[block.name],
                                                 sig[block.inputs],
                                                 block.params)
        self.samples += 1
        self._last_time = t
        self._stepped = True
        return float(sig[self._out[0]]), float(sig[self._out[1]])

    def _check_velocity(self, measured_velocity):
        """Return the measured velocities as an array, or None."""
        if measured_velocity is None:
            if self.inner_loop:
                raise ValueError("measured_velocity: this controller closes "
                                 "an inner velocity loop and needs robot A's "
                                 "measured body velocities (u, r) at every "
                                 "step")
            return None
        if not self.inner_loop:
            raise ValueError("measured_velocity: this controller has no inner "
                             "velocity loop to use it; build it from a "
                             "scenario with inner_loop='pi' or 'adaptive'")
        return as_sample_vector(measured_velocity, "measured_velocity", 2)

    def _check_time(self, t):
        """Return `t` as a float if it is the next sample's time."""
        t = as_finite_scalar(t, "t")
        last = self._last_time
        if last is None:
            return t
        expected = last + self.sample_time
        slack = (TIME_TOLERANCE * self.sample_time
                 + 4 * np.spacing(abs(expected)))
        if abs(t - expected) <= slack:
            return t
        periods = (t - last) / self.sample_time
        if t <= last:
            what = ("repeats the previous sample's time" if t == last
                    else "goes back from the previous sample")
        elif abs(periods - round(periods)) * self.sample_time <= slack:
            what = (f"leaves a gap of {round(periods)} sample times "
                    f"({round(periods) - 1} samples missed)")
        else:
            what = f"is {periods:.6g} sample times after the previous one"
        raise ValueError(f"t: expected the next sample at {expected!r} (the "
                         f"previous one, {last!r}, plus sample_time = "
                         f"{self.sample_time!r}), "
                         f"got {t!r}, which {what}; step runs once per "
                         f"sample (call it for each sample, or reset())")

    def description(self):
        """Return what the state belongs to: sample time, rule, blocks.

        Returns
        -------
        dict
            ``sample_time``, ``discretization`` and, for each block with
            states, its name, state names and fingerprint.
        """
        return {"sample_time": self.sample_time,
                "discretization": self.discretization,
                "blocks": [{"name": b.name, "states": b.states,
                            "fingerprint": b.fingerprint()}
                           for b in self._blocks if b.nstates]}

    def save(self, path):
        """Write the state (gains, model state, samples, time) as JSON.

        Parameters
        ----------
        path : str or path-like
            File to write.
        """
        content = {"format": STATE_FORMAT, "law": self.description(),
                   "samples": self.samples, "time": self._last_time,
                   "state": {name: z.tolist()
                             for name, z in self.state.items()}}
        pathlib.Path(path).write_text(json.dumps(content, indent=1))

    def load(self, path):
        """Restore a state written by `save`, after checking it.

        Parameters
        ----------
        path : str or path-like
            File written by `save` of a controller with the same law.

        Raises
        ------
        ValueError
            For any file that cannot be loaded, with one message that
            starts with ``path: cannot read a controller state from``
            and the file name, then the reason: the file is missing or
            unreadable, is not JSON (or is nested too deeply to parse),
            is not a state file, belongs to another law (sample time,
            rule, blocks or law parameters differ), or holds a value of
            the wrong type (numbers must be JSON numbers, not strings
            or booleans), size or a non-finite one. The controller is
            then unchanged.
        """
        try:
            state, samples, last_time = self._parse(_read(path))
        except _UNREADABLE as exc:
            raise ValueError(f"path: cannot read a controller state from "
                             f"{str(path)!r}: {exc}") from None
        self._state.update(state)
        self.samples, self._last_time = samples, last_time
        self._stepped = False

    def _parse(self, content):
        """Return the checked state, sample count and last time."""
        _check_same_law(content["law"], self.description())
        samples = content.get("samples")
        if isinstance(samples, bool) or not isinstance(samples, int) \
                or samples < 0:
            raise ValueError(f"'samples' must be an integer >= 0, got "
                             f"{samples!r}")
        last_time = content.get("time")
        if content["format"] == STATE_FORMAT and "time" not in content:
            raise ValueError("'time' is missing (the last sample's time, "
                             "or null)")
        if last_time is not None:
            last_time = as_finite_scalar(last_time, "'time'")
        stored = content.get("state")
        if not isinstance(stored, dict) or set(stored) != set(self.state):
            raise ValueError(f"'state' must hold the blocks "
                             f"{sorted(self.state)}")
        state = {name: as_real_list(stored[name], f"state[{name!r}]",
                                    self._state[name].size)
                 for name in stored}
        return state, samples, last_time


def _read(path):
    """Parse a state file; check its format and that it has a law."""
    content = json.loads(pathlib.Path(path).read_text())
    formats = (STATE_FORMAT, *_FORMATS_WITHOUT_TIME)
    if not isinstance(content, dict) or content.get("format") not in formats:
        found = (content.get("format") if isinstance(content, dict)
                 else type(content).__name__)
        raise ValueError(f"not a state file of format {STATE_FORMAT!r} "
                         f"(found {found!r})")
    if not isinstance(content.get("law"), dict):
        raise ValueError("the file has no description of its law")
    return content


def _check_same_law(stored, own):
    sample_time = stored.get("sample_time")
    if sample_time is not None:
        sample_time = as_finite_scalar(sample_time, "law 'sample_time'")
    for key, value in (("sample_time", sample_time),
                       ("discretization", stored.get("discretization"))):
        if value != own[key]:
            raise ValueError(f"the state belongs to another law: {key} "
                             f"{value!r} != {own[key]!r}")
    theirs = stored.get("blocks")
    if not isinstance(theirs, list) or [
            (b.get("name"), b.get("states")) for b in theirs
            if isinstance(b, dict)] != [(b["name"], b["states"])
                                        for b in own["blocks"]]:
        raise ValueError("the state belongs to another law: its blocks or "
                         "state names differ")
    for mine, other in zip(own["blocks"], theirs):
        probe = as_real_list(other.get("fingerprint"),
                             f"fingerprint of {mine['name']!r}",
                             len(mine["fingerprint"]))
        if not all(math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
                   for a, b in zip(mine["fingerprint"], probe)):
            raise ValueError(f"the state belongs to another law: block "
                             f"{mine['name']!r} computes differently "
                             f"(other P, learning rates or modification)")
