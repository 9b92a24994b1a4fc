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

import dataclasses

import numpy as np

from ..._memory import batch_bytes, check_memory
from ..._validation import as_matrix, as_vector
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

    Only the per-run fields need a check: the others equal the design's.
    """
    p = design.Bm.shape[1]
    return design.replace(
        name=run.name, description=run.description,
        posture_a=tuple(as_vector(run.posture_a, "posture_a", 3)),
        posture_b=tuple(as_vector(run.posture_b, "posture_b", 3)),
        K1_0=as_matrix(run.K1_0, "K1_0", (2, 3)),
        K2_0=as_matrix(run.K2_0, "K2_0", (2, p)),
        xm0=as_vector(run.xm0, "xm0", 3), r=as_vector(run.r, "r", p),
        robot=design.robot if _seed_of(run.robot) is None
        else design.robot.replace(noise_seed=run.robot.noise_seed))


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
                checked = run.check()
                loop, blocks = loop_blocks(checked, controller)
                # each design packs its own parameters; designs of one
                # structure share the generated module (and a group)
                design = _Design(LoopCode(loop), loop, blocks, checked,
                                 loop_inputs(checked, loop, timepts))
                design.theta(_seed_of(checked.robot), horizon)
                if key is not None:
                    designs[key] = design
            else:
                if run.robot is not None:
                    run.robot.check()       # the seed is the run's own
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
    groups = {}
    horizon = float(timepts[-1])
    for i, controller, design, checked in plan:
        try:
            theta = design.theta(_seed_of(checked.robot), horizon)
            z0 = loop_initial_state(design.loop, checked, design.blocks)
            table = design.velocities.copy()
            table[2:] = np.asarray(checked.r, dtype=float)[:table.shape[0] - 2,
                                                           None]
        except (TypeError, ValueError) as exc:
            _reraise(exc, i)
        code = design.code
        name = controller if isinstance(controller, str) else controller.name
        shape = (code.key, tuple(code.state_labels), tuple(code.input_labels),
                 tuple(code.output_labels))
        group = groups.get(shape)
        if group is None:
            group = groups[shape] = Group(code, [], [], [], [], [], [])
        group.runs.append(i)
        group.z0.append(z0)
        group.theta.append(theta)
        group.table.append(table)
        group.names.append(name)
        group.scenarios.append(checked)
    return [_stacked(group) for group in groups.values()]


def _stacked(group):
    """The group with its per-run lists stacked into arrays."""
    widths = {theta.size for theta in group.theta}
    if len(widths) > 1:      # e.g. noise tables of other lengths
        width = max(widths)
        group.theta = [np.pad(theta, (0, width - theta.size))
                       for theta in group.theta]
    group.z0 = np.array(group.z0, dtype=float)
    group.theta = np.array(group.theta, dtype=float)
    group.table = np.ascontiguousarray(np.array(group.table, dtype=float))
    return group
