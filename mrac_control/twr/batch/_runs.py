"""The runs of a batch as loops, initial states, inputs and parameters.

A run is a `Scenario` and a controller. Runs that differ only in their
*per-run* fields -- initial postures, initial gains, x_m(0), the
reference input r and the noise seed -- share one loop: it is built
once (`twr.loop_blocks`, the loop `twr.simulate` runs) and each run gets
its own initial state (`twr.loop_initial_state`), input table
(`twr.loop_inputs`) and parameter vector (the noise seed is a parameter
of the robot block). Every other field changes the design (gains,
Lyapunov matrix, robot options, velocities) and gets its own loop.
"""

import collections
import copy
import dataclasses
import threading

import numpy as np

from ..._memory import batch_bytes, check_memory
from ..._validation import as_matrix, as_positive_scalar, as_vector
from ..control.registry import CONTROLLERS
from ..scenario import Scenario, scenario_fields
from ..simulate import loop_blocks, loop_initial_state, loop_inputs
from ...engine.codegen import LoopCode

__all__ = ["Group", "group_runs", "plan_runs", "plan_bytes",
           "PER_RUN_FIELDS"]

#: Scenario fields that do not change a run's loop (role ``'per_run'``).
PER_RUN_FIELDS = scenario_fields("per_run")
_DESIGN_FIELDS = tuple(f.name for f in dataclasses.fields(Scenario)
                       if f.name not in PER_RUN_FIELDS)


@dataclasses.dataclass
class Group:
    """Runs that share one loop structure.

    Attributes
    ----------
    code : LoopCode
        The generated functions of the loop.
    runs : list of int
        Indices of the runs in the batch.
    z0 : ndarray, (M, nz)
    theta : ndarray, (M, ntheta)
    table : ndarray, (M, nin, nt)
        Each run's inputs at the output times.
    names : list of str
        Controller name of each run.
    watch : ndarray of int
        Indices of the watched (gain) states.
    """

    code: LoopCode
    runs: list
    z0: list
    theta: list
    table: list
    names: list
    scenarios: list


def _seed_of(robot):
    """The noise seed of a run's robot A (None: no seeded noise)."""
    return getattr(robot, "noise_seed", None)


def _robot_key(robot):
    if _seed_of(robot) is None:
        return robot
    return dataclasses.replace(robot, noise_seed=0)


def _design_key(run, controller):
    """A hashable key of a run's design, or None when it has none."""
    parts = [controller if isinstance(controller, str) else id(controller)]
    for label in _DESIGN_FIELDS:
        value = getattr(run, label)
        if label == "robot":
            value = _robot_key(value)
        try:
            hash(value)
            parts.append(value)
        except TypeError:
            if isinstance(value, np.ndarray) and value.dtype != object:
                parts.append((value.dtype.str, value.shape, value.tobytes()))
            elif isinstance(value, dict) and not value:
                parts.append("{}")
            else:
                return None
    return tuple(parts)


def _per_run_checked(run, design):
    """Return `run` checked, reusing the checked `design` of its key.

    Only the per-run fields need a check: the others equal the design's,
    so the copy takes them as they are (a scenario's own check would
    solve its Lyapunov equation again, run by run).
    """
    if not isinstance(run.name, str):
        raise TypeError(f"name: expected a str, got {type(run.name).__name__}")
    if run.robot is not None:
        run.robot.check()           # the seed is the run's own
    p = design.Bm.shape[1]
    checked = copy.copy(design)
    checked.name, checked.description = run.name, run.description
    checked.posture_a = tuple(as_vector(run.posture_a, "posture_a", 3))
    checked.posture_b = tuple(as_vector(run.posture_b, "posture_b", 3))
    checked.K1_0 = as_matrix(run.K1_0, "K1_0", (2, 3))
    checked.K2_0 = as_matrix(run.K2_0, "K2_0", (2, p))
    checked.xm0 = as_vector(run.xm0, "xm0", 3)
    checked.r = as_vector(run.r, "r", p)
    checked.horizon = as_positive_scalar(run.horizon, "horizon")
    checked.output_spacing = as_positive_scalar(run.output_spacing,
                                                "output_spacing")
    if _seed_of(run.robot) is not None:
        checked.robot = design.robot.replace(noise_seed=run.robot.noise_seed)
    return checked


def _reraise(exc, i):
    if str(exc).startswith("controller"):
        raise exc
    raise type(exc)(f"scenarios[{i}].{exc}") from None


@dataclasses.dataclass
class _Design:
    """A loop built once for the runs that share its design."""

    code: LoopCode
    loop: object
    blocks: object
    checked: Scenario
    velocities: np.ndarray
    thetas: dict = dataclasses.field(default_factory=dict)

    def theta(self, seed, horizon):
        """The parameter vector of the runs with noise seed `seed`."""
        if seed not in self.thetas:
            params = {} if seed is None else {"noise_seed": seed}
            self.thetas[seed] = self.code.theta(params, horizon)
        return self.thetas[seed]

    def sizes(self):
        """(states, outputs, inputs, parameters) of one run."""
        code = self.code
        return (len(code.state_labels), len(code.output_labels),
                len(code.input_labels), next(iter(self.thetas.values())).size)


#: Loops built by earlier calls, by design key (named controllers only,
#: the most recent `BUILT_SIZE`): building a loop costs more than
#: stepping one run, so a call of one run on a design built before costs
#: about its stepping.
_BUILT = collections.OrderedDict()
BUILT_SIZE = 32
_BUILT_LOCK = threading.Lock()      # sweeps may plan on threads


def _built(key, run, controller):
    """((checked scenario, loop, blocks, LoopCode), fresh) of a design.

    Fresh (True): built now from `run`, whose checked copy comes first;
    else the design of an earlier run with the same key.
    """
    cacheable = key is not None and isinstance(controller, str)
    if cacheable:       # a name registered again builds anew
        key = (key, CONTROLLERS.get(controller))
        with _BUILT_LOCK:
            if key in _BUILT:
                _BUILT.move_to_end(key)
                return _BUILT[key], False
    checked = run.check()
    loop, blocks = loop_blocks(checked, controller)
    built = (checked, loop, blocks, LoopCode(loop))
    if cacheable:
        with _BUILT_LOCK:
            _BUILT[key] = built
            while len(_BUILT) > BUILT_SIZE:
                _BUILT.popitem(last=False)
    return built, True


def plan_runs(runs, controllers, timepts):
    """Check the runs and build their loops, before any per-run array.

    Returns a list of (run index, controller, design, checked scenario);
    each design has packed the parameters of its first run, so that its
    `sizes` are known.
    """
    designs, plan = {}, []
    horizon = float(timepts[-1])
    for i, (run, controller) in enumerate(zip(runs, controllers)):
        try:
            key = _design_key(run, controller)
            design = designs.get(key) if key is not None else None
            if design is None:
                (base, loop, blocks, code), fresh = _built(key, run,
                                                           controller)
                checked = base if fresh else _per_run_checked(run, base)
                # each design packs its own parameters; designs of one
                # structure share the generated module (and a group)
                design = _Design(code, loop, blocks, base,
                                 loop_inputs(base, loop, timepts))
                design.theta(_seed_of(checked.robot), horizon)
                if key is not None:
                    designs[key] = design
            else:
                checked = _per_run_checked(run, design.checked)
        except (TypeError, ValueError) as exc:
            _reraise(exc, i)
        plan.append((i, controller, design, checked))
    return plan


def plan_bytes(plan, points):
    """Bytes the runs of `plan` allocate on `points` time points."""
    return sum(batch_bytes(1, *design.sizes(), points)
               for _, _, design, _ in plan)


def group_runs(runs, controllers, timepts, memory_limit=None):
    """Sort the runs into groups of one loop structure each.

    Parameters
    ----------
    runs : list of Scenario
    controllers : list
        One controller (name or block) per run.
    timepts : ndarray
        Output times (the input tables are sampled there).
    memory_limit : float, optional
        Bytes the runs' arrays may take (see `mrac_control._memory`);
        checked before they are allocated.

    Returns
    -------
    list of Group
    """
    plan = plan_runs(runs, controllers, timepts)
    check_memory(plan_bytes(plan, timepts.size), memory_limit, "scenarios",
                 f"{len(plan):,} runs x {timepts.size:,} time points "
                 f"(states, outputs, inputs, parameters)",
                 "simulate fewer runs at a time (twr.sweeps.sweep and "
                 "twr.sweeps.monte_carlo run them in chunks) or on fewer time "
                 "points (horizon, timepts)")
    members = {}
    for entry in plan:
        code = entry[2].code
        shape = (code.key, tuple(code.state_labels), tuple(code.input_labels),
                 tuple(code.output_labels))
        members.setdefault(shape, []).append(entry)
    horizon = float(timepts[-1])
    return [_group(entries, horizon) for entries in members.values()]


def _group(plan, horizon):
    """The group of `plan`'s runs (one structure), its arrays filled."""
    z0, theta, table, names = [], [], None, []
    for k, (i, controller, design, checked) in enumerate(plan):
        try:
            theta.append(design.theta(_seed_of(checked.robot), horizon))
            z0.append(loop_initial_state(design.loop, checked, design.blocks))
            if table is None:
                table = np.empty((len(plan),) + design.velocities.shape)
            table[k] = design.velocities
            table[k, 2:] = np.asarray(checked.r, dtype=float)[
                :table.shape[1] - 2, None]
        except (TypeError, ValueError) as exc:
            _reraise(exc, i)
        names.append(controller if isinstance(controller, str)
                     else controller.name)
    group = Group(plan[0][2].code, [entry[0] for entry in plan], z0, theta,
                  table, names, [entry[3] for entry in plan])
    return _stacked(group)


def _stacked(group):
    """The group with its per-run lists stacked into arrays."""
    widths = {theta.size for theta in group.theta}
    if len(widths) > 1:      # e.g. noise tables of other lengths
        width = max(widths)
        group.theta = [np.pad(theta, (0, width - theta.size))
                       for theta in group.theta]
    group.z0 = np.array(group.z0, dtype=float)
    group.theta = np.array(group.theta, dtype=float)
    return group
