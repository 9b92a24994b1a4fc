"""Simulation of many variants of the tracking loop at once."""

import numpy as np

from ...kernel.jit import numba_available
from ..._memory import as_memory_limit
from ..._validation import (as_budget, as_positive_scalar, as_solver_method,
                            as_vector)
from ...sim.guards import DEFAULT_MAX_STEPS, DEFAULT_MAX_WALL_TIME
from ..scenario import Scenario
from ..simulate import time_points
from ...sim.response import as_guards
from ...engine.runners import (BATCH_ENGINES, check_method, check_options,
                               group_outputs, integrate_group,
                               resolve_engine)
from ...sim.engines import BATCH_ATOL, BATCH_RTOL
from ..guards import (COMMAND_SIGNALS, command_bounds, velocity_bounds,
                      wheel_limits)
from ._runs import group_runs
from .response import BatchResponse

__all__ = ["simulate_batch", "BATCH_ENGINES", "numba_available",
           "check_options", "command_limits", "list_of",
           "run_groups", "batch_guards",
           "time_grid"]


def list_of(items, name, kind, expected, noun):
    """Return `items` as a non-empty list of `kind` instances."""
    items = list(items)
    if not items:
        raise ValueError(f"{name}: needs at least one {noun}")
    for i, item in enumerate(items):
        if not isinstance(item, kind):
            raise TypeError(f"{name}[{i}]: expected {expected}, got "
                            f"{type(item).__name__}")
    return items


def _runs(scenarios):
    if isinstance(scenarios, Scenario):
        return [scenarios]
    if isinstance(scenarios, (str, bytes)) or not hasattr(scenarios, "__len__"):
        raise TypeError(f"scenarios: expected a Scenario or a sequence of "
                        f"them, got {type(scenarios).__name__}")
    return list_of(scenarios, "scenarios", Scenario, "a Scenario",
                    "scenario")


def _controllers(controller, n):
    if isinstance(controller, (list, tuple)):
        if len(controller) != n:
            raise ValueError(f"controller: expected one controller or {n} "
                             f"(one per scenario), got {len(controller)}")
        return list(controller)
    return [controller] * n


def time_grid(runs, horizon, timepts):
    """Return the common output times of the runs."""
    if timepts is not None:
        if horizon is not None:
            raise ValueError("horizon: give horizon or timepts, not both")
        grid = as_vector(timepts, "timepts")
        if grid.size < 2 or np.any(np.diff(grid) <= 0):
            raise ValueError("timepts: needs at least 2 strictly increasing "
                             "times")
        return grid
    if horizon is None:
        horizons = {as_positive_scalar(run.horizon, f"scenarios[{i}].horizon")
                    for i, run in enumerate(runs)}
        if len(horizons) > 1:
            raise ValueError(f"horizon: the scenarios have different "
                             f"horizons {sorted(horizons)}; pass horizon or "
                             f"timepts")
    steps = {as_positive_scalar(run.output_spacing,
                                f"scenarios[{i}].output_spacing")
             for i, run in enumerate(runs)}
    if len(steps) > 1:
        raise ValueError(f"timepts: the scenarios have different "
                         f"output_spacing "
                         f"{sorted(steps)}; pass timepts")
    return time_points(runs[0], horizon)


def batch_guards(guards, *, wall_time=False):
    """Return `guards` checked for the batch integrator.

    ``Guards()`` for None. The batch integrator applies ``gain_bound``,
    ``bounds``, ``max_steps`` and ``on_divergence``; it refuses a number
    as ``state_bound`` (bound the states by label in ``bounds``) and,
    unless `wall_time`, as ``max_wall_time`` (its runs share one
    integration; ``max_steps`` is their budget).

    Parameters
    ----------
    guards : Guards or None
    wall_time : bool, optional
        Accept a ``max_wall_time`` (a path run by `guarded_response`).

    Returns
    -------
    Guards

    Raises
    ------
    ValueError
        Naming ``guards``, for a guard the path cannot apply.
    TypeError
        If `guards` is not a `mrac_control.Guards`.
    """
    guards = as_guards(guards)
    if not wall_time and as_budget(guards.max_wall_time, "max_wall_time",
                                   DEFAULT_MAX_WALL_TIME) is not None:
        raise ValueError("guards: max_wall_time is a guard of the 'python' "
                         "engine of mc.simulate and twr.simulate only; the "
                         "batch integrator's budget is max_steps")
    if guards.state_bound is not None and not isinstance(guards.state_bound,
                                                         str):
        raise ValueError("guards: state_bound is not applied by the batch "
                         "integrator; bound the states by label in "
                         "guards.bounds")
    return guards


def guard_bounds(loop, guards, limits):
    """`limits` (by label) with the labels of ``guards.bounds`` replaced."""
    labels = list(loop.state_labels) + list(loop.output_labels)
    for label, bound in (guards.bounds or {}).items():
        if label not in labels:
            raise ValueError(f"guards: bounds[{label!r}] names no state or "
                             f"output of the loop {loop.name!r}")
        limits[label] = float(bound)
    return limits


def _flag(value, name):
    if not isinstance(value, bool):
        raise TypeError(f"{name}: expected a bool, got "
                        f"{type(value).__name__}")
    return value


def command_limits(group, engine, specialise, timepts, velocity_bound="auto",
                   windup_factor="auto", method="RK45"):
    """Return each run's velocity and windup bounds, as `twr.simulate`'s.

    Returns a dict of output label to (M,) bounds (inf: none), from
    `mrac_control.twr.guards.command_bounds` of each run's commands at
    the first output time; a run that starts at a bound is refused with
    the `ValueError` of `twr.simulate`, naming the run.
    """
    labels = group.code.output_labels
    if not set(COMMAND_SIGNALS) <= set(labels):
        return {}
    start = group_outputs(group, engine, specialise, group.z0[:, :, None],
                          timepts[:1], method)[:, :, 0]
    limits = {label: np.full(len(group.runs), np.inf)
              for label in COMMAND_SIGNALS}
    for k, (i, scenario) in enumerate(zip(group.runs, group.scenarios)):
        initial = {label: float(start[k, labels.index(label)])
                   for label in COMMAND_SIGNALS}
        bounds = command_bounds(initial, wheel_limits(scenario),
                                velocity_bound, windup_factor,
                                run=f"scenarios[{i}]")
        for label, bound in bounds.items():
            limits[label][k] = bound
    return {label: bound for label, bound in limits.items()
            if np.isfinite(bound).any()}


def run_groups(groups, timepts, *, rtol, atol, max_step, guards=None,
               engine="auto", parallel=True, specialise=False,
               velocity_bound="auto", windup_factor="auto", method="RK45"):
    """Integrate groups of runs; return a `BatchResponse`.

    Each run is bounded as `twr.simulate` bounds it: `guards`
    (`batch_guards`; default ``Guards()``; its ``on_divergence`` is the
    caller's), commanded velocities and windup (`command_limits`).
    """
    guards = batch_guards(guards)
    gain_bound = guards.gain_bound
    max_steps = as_budget(guards.max_steps, "max_steps", DEFAULT_MAX_STEPS,
                          integer=True)
    outcomes, engines = [], []
    for group in groups:
        which = resolve_engine(engine, group.code, method)
        limits = guard_bounds(group.code.loop, guards, command_limits(
            group, which, specialise, timepts, velocity_bound,
            windup_factor, method))
        outcomes.append(integrate_group(
            group, timepts, rtol=rtol, atol=atol, max_step=max_step,
            gain_bound=gain_bound, max_steps=max_steps, engine=which,
            parallel=parallel, specialise=specialise, signal_bounds=limits,
            method=method))
        engines.append(which)
    return BatchResponse(timepts, groups, outcomes, engines,
                         specialise=specialise)


def simulate_batch(scenarios, horizon=None, *, controller="mrac",
                   timepts=None,
                   rtol=BATCH_RTOL, atol=BATCH_ATOL, max_step=None,
                   guards=None, velocity_bound="auto",
                   windup_factor="auto", engine="auto", parallel=True,
                   method="RK45", memory_limit=None, specialise=False):
    """Simulate many variants of the tracking loop at once.

    Each run is a `Scenario` -- anything `mrac_control.twr.simulate`
    accepts: any controller, robust modification or features of the law,
    a realistic robot (`RobotOptions`, seeded noise), time-varying
    reference velocities (trajectories) -- closed by a controller. The
    loop of each run is the one `twr.simulate` integrates
    (`twr.build_loop`); its right-hand side is generated from the blocks'
    own equations (`mrac_control.kernel`), so the two paths compute the
    same thing. Runs that share a design share one loop and differ in
    their initial state, inputs and noise seed.

    **Integrator.** Every run is integrated with its *own* adaptive
    step by the Dormand-Prince 5(4) pair (the default `method`), exactly
    the algorithm of `scipy.integrate.solve_ivp` with ``method='RK45'``
    (same initial step, error norm, step-size controller and dense
    output), or by the 8(5,3) pair of ``method='DOP853'``, likewise;
    the inputs are interpolated between the output times as
    `control.input_output_response` does. A run is integrated as if it
    were alone.

    **Engines** (the names of `mrac_control.sim.engines.ENGINES`).
    ``'compiled_dopri'`` compiles the generated loop and the package's
    Dormand-Prince integrator together (numba ``prange`` over the runs;
    numba caches the code on disk, so a loop structure compiles once per
    machine); ``'compiled'`` runs `solve_ivp` run by run on the compiled
    right-hand side, ``'generated'`` on the Python one (slow, no
    compiler needed); ``'auto'`` (default) takes ``'compiled_dopri'``
    when numba is installed and every block is a kernel, else
    ``'generated'``. The python-control engine (``'python'``) runs one
    run at a time, in `twr.simulate`.

    Parameters
    ----------
    scenarios : Scenario or sequence of Scenario
        The runs.
    horizon : float, optional
        Horizon (s); default the scenarios' common ``horizon``.
    controller : str, IO system or sequence of them, optional
        One controller for all runs or one per run. Default ``'mrac'``.
    timepts : array_like, optional
        Output times (default 0, output_spacing, ..., horizon of the
        scenarios).
    rtol, atol : float, optional
        Tolerances; defaults `mrac_control.sim.engines.BATCH_RTOL` =
        1e-9 and `BATCH_ATOL` = 1e-11, tighter than `twr.simulate`'s
        (1e-6 and 1e-9) on purpose: see `BATCH_RTOL`.
    max_step : float, optional
        Largest step.
    guards : mrac_control.Guards, optional
        What stops a run, as in `twr.simulate`; default ``Guards()``:
        ``gain_bound='auto'`` (the bound
        `mrac_control.sim.guards.default_gain_bound` gives each run from
        its initial gains, 100 times the largest, at least 100),
        ``max_steps='auto'`` (`mrac_control.sim.guards.DEFAULT_MAX_STEPS`
        = 10,000 step attempts per run, accepted or rejected; a run that
        spends it stops, flagged), ``bounds`` by state or output label
        (they replace a command's velocity bound) and
        ``on_divergence``: when a run diverges (a gain or a command at
        its bound, a non-finite state, the budget spent), raise
        `DivergenceError` naming the run, time and signal (``'raise'``,
        default), or flag it in ``BatchResponse.diverged`` (its states
        are NaN after the stop). A number as ``max_wall_time`` or
        ``state_bound`` is refused (`batch_guards`).
    velocity_bound, windup_factor : 'auto', float or None, optional
        Stop a run whose commanded velocity reaches the bound, or, with
        a wheel-speed limit, exceeds this many times what the wheels
        deliver (``reason='windup'``); a run whose commands start at
        their bound is refused. As in `twr.simulate` (defaults 1e3 and
        10, `mrac_control.twr.guards`).
    engine : {'auto', 'compiled_dopri', 'compiled', 'generated'}, optional
        See **Engines** above. Default ``'auto'``.
    parallel : bool, optional
        Use numba's threads (default True); the sweeps switch it off
        inside executor workers. A group of at most four runs (one of
        the threads' chunks) runs on one thread either way, so it runs
        serially and does not compile the threaded loop.
    method : str, optional
        The `scipy.integrate.solve_ivp` method. ``'compiled_dopri'`` runs
        ``'RK45'`` (Dormand-Prince 5(4), quartic dense output) and
        ``'DOP853'`` (8(5,3), 12 evaluations a step and 3 more for each
        step that holds output times, 7th-order dense output), each step
        for step as `solve_ivp`, and refuses another (``'auto'`` then
        takes ``'compiled'``); ``'compiled'`` and ``'generated'`` run
        any. DOP853 pays with few output points at tight tolerances:
        on the paper batch at rtol 1e-9 it takes 55 % of RK45's
        evaluations with 21 output points (1.8x to 2x less CPU), 65 %
        with 2,001, where the dense output's stages are paid at every
        step (1.5x); at rtol 1e-6 the two take as many and RK45 is as
        fast. Each method compiles its own module (once per
        machine). Default ``'RK45'``.
    memory_limit : float, optional
        Bytes the batch may allocate: its estimate (below) is checked
        before any per-run array is made, and a batch above the limit
        is refused with a `MemoryBudgetError` naming ``scenarios``.
        Default None: a quarter of the machine's physical memory
        (`mrac_control._memory.default_memory_limit`).
    specialise : bool, optional
        Compile the loop specialised on its runs' structure: every
        block's sizes, codes and flags as literals, so numba unrolls the
        loops they bound (``'compiled_dopri'`` engine; runs of different
        structures in one group fall back to the general code). Faster
        per run, one more compile per structure (cached on disk): worth
        it for a structure that runs again. Default False.

    Returns
    -------
    BatchResponse
        All runs on one time grid, with their status and stop times.

    Raises
    ------
    ValueError, TypeError
        For bad arguments; a bad field of run i is reported as
        ``scenarios[i].<field>: ...``, a run whose commands start at
        their bound as ``velocity_bound: scenarios[i]: ...``.
    MemoryBudgetError
        A `ValueError`: the batch's estimated memory is above
        `memory_limit` (or a run's noise grid is, naming ``noise_spacing``).
    DivergenceError
        With ``guards.on_divergence='raise'``, for the first diverged
        run.

    Notes
    -----
    The memory estimate: every run holds its states, outputs and inputs
    at each of the :math:`n_t` output times and its parameter vector
    (seeded noise samples included); inputs and parameters are built run
    by run, then stacked, so they count twice, at 8 bytes a number:

    .. math::

        8 \\sum_{\\text{runs}} \\big((n_z + n_y + 2 n_u)\\, n_t
        + 2 n_\\theta\\big)

    Examples
    --------
    >>> import numpy as np
    >>> from mrac_control import twr
    >>> base = twr.paper_scenario()
    >>> runs = [base.replace(posture_a=(0.2, 3.0, psi))
    ...         for psi in np.linspace(0, np.pi, 4)]
    >>> batch = twr.batch.simulate_batch(runs, horizon=10)
    >>> batch.final_position_error.shape
    (4,)
    """
    runs = _runs(scenarios)
    controllers = _controllers(controller, len(runs))
    guards = batch_guards(guards)
    rtol, atol, max_step, _, _ = check_options(
        rtol, atol, max_step, guards.gain_bound, guards.max_steps,
        guards.on_divergence, engine)
    method = check_method(as_solver_method(method, "method"), engine)
    velocity_bounds(None, velocity_bound, windup_factor)   # check them
    parallel = _flag(parallel, "parallel")
    specialise = _flag(specialise, "specialise")
    if specialise and engine in ("compiled", "generated"):
        raise ValueError(f"specialise: only the compiled integrator "
                         f"(engine='compiled_dopri' or 'auto') runs a "
                         f"specialised module, got engine={engine!r}")
    memory_limit = as_memory_limit(memory_limit)
    grid = time_grid(runs, horizon, timepts)
    groups = group_runs(runs, controllers, grid, memory_limit)
    batch = run_groups(groups, grid, rtol=rtol, atol=atol, max_step=max_step,
                       guards=guards, engine=engine, parallel=parallel,
                       specialise=specialise,
                       velocity_bound=velocity_bound,
                       windup_factor=windup_factor, method=method)
    if guards.on_divergence == "raise" and batch.diverged.any():
        raise batch.divergence(int(np.flatnonzero(batch.diverged)[0]))
    return batch
