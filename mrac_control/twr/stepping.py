"""A digital tracking controller stepped one sample at a time.

`TrackingController` runs the sampled controller of `sampled_loop` on a
robot: each call of `TrackingController.step` takes the measured posture
and the reference and returns the velocity commands. It calls the
blocks' own Python functions (the functions the python-control blocks
are built from), never python-control itself, so a step costs tens of
microseconds; the state (gains, reference-model state, sample count)
lives in the object and can be saved to and loaded from a JSON file.
"""

import json
import math
import pathlib

import control as ct
import numpy as np

from .._validation import as_sample_time, as_vector
from .controllers import ControllerBlocks
from .sampled import SampledLoop, digital_controller, sampled_loop
from .scenario import Scenario

__all__ = ["TrackingController", "STATE_FORMAT"]

#: Identifier written in every state file.
STATE_FORMAT = "mrac_control.twr.TrackingController/1"


class _Block:
    """One sampled block as plain functions on arrays."""

    def __init__(self, block, index):
        self.name, self.nstates = block.name, block.nstates
        self.states = list(block.state_labels)
        self.inputs = np.array([index[s] for s in block.input_labels], int)
        self.outputs = np.array([index[s] for s in block.output_labels], int)
        self.params = dict(block.params)
        if isinstance(block, ct.StateSpace):
            A, B, C, D = (np.asarray(M, dtype=float)
                          for M in (block.A, block.B, block.C, block.D))
            self.update = lambda t, z, v, params: A @ z + B @ v
            self.output = lambda t, z, v, params: C @ z + D @ v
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


def _order(blocks, known):
    """Order the blocks so that each one's inputs are known."""
    known, pending, ordered = set(known), list(blocks), []
    while pending:
        ready = [b for b in pending if set(b.input_labels) <= known]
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

    The same discrete law as `simulate(..., sample_time=Ts)`: at sample
    k the posture error of the measured posture (eq. 13), the sampled
    law (e.g. the Euler or trapezoidal MRAC of
    `mrac_control.discrete.discretize_law`), the ZOH reference model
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
    Ts : float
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
        If `Ts` is not > 0 or `source` is none of the above.

    Notes
    -----
    `state` holds each block's state as its sampled block defines it:
    for the trapezoidal rule the gain states lag the gains in use by
    half a step (see `mrac_control.discrete.discretize_law`).
    """

    def __init__(self, source, Ts, *, controller="mrac", discretization=None,
                 reference=None):
        self.Ts = as_sample_time(Ts, "Ts", allow_continuous=False)
        digital, Z0, blocks = self._loop(source, controller, discretization)
        rules = {b.sampling["rule"] for b in blocks if hasattr(b, "sampling")}
        self.discretization = (rules.pop() if len(rules) == 1
                               else discretization or "euler")
        inputs = list(digital.input_labels)
        names = list(dict.fromkeys(
            inputs + [s for b in blocks for s in b.output_labels]))
        index = {name: i for i, name in enumerate(names)}
        self._blocks = [_Block(b, index) for b in _order(blocks, inputs)]
        self._signals = np.zeros(len(names))
        self._n_ref = len(inputs) - 8
        self._r = (np.zeros(self._n_ref) if reference is None
                   else as_vector(reference, "reference", self._n_ref))
        if reference is None and isinstance(source, Scenario):
            self._r = np.asarray(source.check().r[:self._n_ref], float)
        self._out = np.array([index["u_a"], index["r_a"]], int)
        self._initial = self._split(blocks, Z0)
        self.reset()

    def _loop(self, source, controller, discretization):
        if isinstance(source, SampledLoop):
            if source.controller.dt != self.Ts:
                raise ValueError(f"source: sampled at dt={source.controller.dt}"
                                 f", not Ts={self.Ts}")
            return source.controller, source.Z0, source.blocks
        if isinstance(source, ControllerBlocks):
            return digital_controller(source, self.Ts, discretization)
        if isinstance(source, Scenario):
            loop = sampled_loop(source, self.Ts, controller, discretization)
            return loop.controller, loop.Z0, loop.blocks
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
        """Return to the initial gains and reference-model state."""
        self._state = {name: z.copy() for name, z in self._initial.items()}
        self.samples = 0

    @property
    def state(self):
        """The state of each block with states, by block name (copies)."""
        return {b.name: self._state[b.name].copy() for b in self._blocks
                if b.nstates}

    def step(self, t, measured_posture, reference):
        """Run one sample: read the posture, return the commands.

        Parameters
        ----------
        t : float
            Time of the sample (s).
        measured_posture : sequence of 3 floats
            Robot A's measured (x_a, y_a, psi_a); psi_a may be wrapped
            to (-pi, pi] or offset by any multiple of 2 pi.
        reference : sequence of 5 floats
            Reference posture and velocities (x_b, y_b, psi_b, u_b, r_b);
            psi_b likewise.

        Returns
        -------
        (float, float)
            The commands (u_a, r_a), to hold until the next sample.
        """
        sig = self._signals
        sig[0:3] = measured_posture
        sig[3:8] = reference
        sig[8:8 + self._n_ref] = self._r
        state = self._state
        for block in self._blocks:
            block.value = sig[block.inputs]
            sig[block.outputs] = block.output(t, state[block.name],
                                              block.value, block.params)
        for block in self._blocks:
            if block.nstates:
                state[block.name] = block.update(t, state[block.name],
                                                 block.value, block.params)
        self.samples += 1
        return float(sig[self._out[0]]), float(sig[self._out[1]])

    def description(self):
        """Return what the state belongs to: sample time, rule, blocks.

        Returns
        -------
        dict
            ``sample_time``, ``discretization`` and, for each block with
            states, its name, state names and fingerprint.
        """
        return {"sample_time": self.Ts, "discretization": self.discretization,
                "blocks": [{"name": b.name, "states": b.states,
                            "fingerprint": b.fingerprint()}
                           for b in self._blocks if b.nstates]}

    def save(self, path):
        """Write the state (gains, model state, sample count) as JSON.

        Parameters
        ----------
        path : str or path-like
            File to write.
        """
        content = {"format": STATE_FORMAT, "law": self.description(),
                   "samples": self.samples,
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
            If the file is not a state file, belongs to another law
            (sample time, rule, blocks or law parameters differ), or a
            state has the wrong size or non-finite entries.
        """
        content = _read(path)
        _check_same_law(content["law"], self.description())
        samples = content.get("samples")
        if isinstance(samples, bool) or not isinstance(samples, int) \
                or samples < 0:
            raise ValueError(f"path: 'samples' must be an integer >= 0, got "
                             f"{samples!r}")
        stored = content.get("state")
        if not isinstance(stored, dict) or set(stored) != set(self.state):
            raise ValueError(f"path: 'state' must hold the blocks "
                             f"{sorted(self.state)}")
        new = {name: as_vector(stored[name], f"path: state[{name!r}]",
                               self._state[name].size) for name in stored}
        self._state.update(new)
        self.samples = samples


def _read(path):
    try:
        content = json.loads(pathlib.Path(path).read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"path: cannot read a controller state from "
                         f"{str(path)!r} ({exc})") from None
    if not isinstance(content, dict) or content.get("format") != STATE_FORMAT:
        raise ValueError(f"path: {str(path)!r} is not a state file of "
                         f"format {STATE_FORMAT!r}")
    if not isinstance(content.get("law"), dict):
        raise ValueError("path: the file has no description of its law")
    return content


def _check_same_law(stored, own):
    for key in ("sample_time", "discretization"):
        if stored.get(key) != own[key]:
            raise ValueError(f"path: the state belongs to another law: "
                             f"{key} {stored.get(key)!r} != {own[key]!r}")
    theirs = stored.get("blocks")
    if not isinstance(theirs, list) or [
            (b.get("name"), b.get("states")) for b in theirs
            if isinstance(b, dict)] != [(b["name"], b["states"])
                                        for b in own["blocks"]]:
        raise ValueError("path: the state belongs to another law: its "
                         "blocks or state names differ")
    for mine, other in zip(own["blocks"], theirs):
        probe = other.get("fingerprint")
        if (not isinstance(probe, list) or len(probe) != len(mine["fingerprint"])
                or not all(math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
                           for a, b in zip(mine["fingerprint"], probe))):
            raise ValueError(f"path: the state belongs to another law: block "
                             f"{mine['name']!r} computes differently "
                             f"(other P, learning rates or modification)")
