"""Parameter sweeps and Monte Carlo runs as pandas DataFrames."""

import itertools
import math
import time

import numpy as np
import pandas as pd
from tqdm import tqdm

from ...kernel.jit import numba_available
from ..._memory import (SWEEP_ROW_BYTES, as_memory_limit, check_memory,
                       sweep_bytes)
from ..._validation import as_positive_scalar
from ..metrics.tracking import METRIC_NAMES
from ..scenario import Scenario, paper_scenario
from ..batch._runs import group_runs, plan_bytes, plan_runs
from ..batch.simulate import (batch_guards, check_options, list_of,
                              run_groups, time_grid)
from ...sim.engines import BATCH_ATOL, BATCH_RTOL
from ...engine.checkpoint import ERROR_COLUMN, run_chunks
from .fingerprint import (grid_description, seed_description,
                          sweep_fingerprint)
from .variants import SWEEP_PARAMETERS, cell_value, scenario_variant

__all__ = ["sweep", "monte_carlo", "DEFAULT_RANGES", "DEFAULT_CHUNK_SIZE"]

#: Monte Carlo ranges of `monte_carlo` by default: robot A starts up to
#: 1 m off its base position in x and y and up to 90 deg off its base
#: heading (uniform).
DEFAULT_RANGES = {"dx_a": (-1.0, 1.0), "dy_a": (-1.0, 1.0),
                  "heading_offset": (-math.pi / 2, math.pi / 2)}
#: Runs per task. Chunks depend only on the number of runs, never on
#: the executor, so every executor gives the same rows.
DEFAULT_CHUNK_SIZE = 250


def _chunk_metrics(runs, controllers, timepts, rtol, atol, guards, engine,
                   parallel, band, memory_limit=None):
    """Integrate one chunk and return its rows (runs in a worker)."""
    groups = group_runs(runs, controllers, timepts, memory_limit)
    batch = run_groups(groups, timepts, rtol=rtol, atol=atol,
                       max_step=np.inf, guards=guards, engine=engine,
                       parallel=parallel)
    rows = batch.metrics(band)
    for i, row in enumerate(rows):
        error = batch.divergence(i)
        row["diverged"] = error is not None
        row["divergence"] = None if error is None else str(error)
    return rows


def _chunk_rows(indices, runs, controllers, *rest):
    """Rows (metrics and run index) of the runs of one chunk."""
    return [dict(values, run=i) for i, values
            in zip(indices, _chunk_metrics(runs, controllers, *rest))]


def _row_metrics(row):
    """The metrics of a row of `run_chunks` (a failed run: NaN, error)."""
    values = {key: row.get(key, math.nan) for key in METRIC_NAMES}
    settle = values["settling_time"]
    if settle is None or (isinstance(settle, float) and math.isnan(settle)):
        values["settling_time"] = None   # read back from a CSV as NaN
    diverged = row.get("diverged", False)
    values["diverged"] = bool(diverged) if isinstance(
        diverged, (bool, np.bool_, int, np.integer)) else False
    divergence = row.get("divergence")
    values["divergence"] = divergence if isinstance(divergence, str) else None
    if row.get(ERROR_COLUMN):
        values[ERROR_COLUMN] = row[ERROR_COLUMN]
    return values


def _grid_columns(grid):
    """The names and value lists of a dict grid, checked."""
    if not grid:
        raise ValueError("grid: needs at least one parameter")
    names = list(grid)
    columns = []
    for name in names:
        values = grid[name]
        if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
            raise TypeError(f"grid[{name!r}]: expected a sequence of "
                            f"values, got {type(values).__name__}")
        if len(values) == 0:
            raise ValueError(f"grid[{name!r}]: has no values")
        columns.append(values)
    return names, columns


def _grid_size(grid):
    """Number of runs of a grid, before its rows are built."""
    if isinstance(grid, dict):
        return math.prod(len(values) for values in _grid_columns(grid)[1])
    return len(grid) if isinstance(grid, (list, tuple)) else 1


def _grid_rows(grid):
    if isinstance(grid, dict):
        names, columns = _grid_columns(grid)
        return [dict(zip(names, combo)) for combo
                in itertools.product(*map(list, columns))]
    if isinstance(grid, (list, tuple)):
        return [dict(row) for row in list_of(grid, "grid", dict,
                                              "a dict of parameters", "run")]
    raise TypeError(f"grid: expected a dict of value lists or a list of "
                    f"dicts, got {type(grid).__name__}")


def _check_names(rows, arg):
    for row in rows:
        for name in row:
            if name not in SWEEP_PARAMETERS:
                raise ValueError(f"{arg}: unknown parameter {name!r}; choose "
                                 f"from {sorted(SWEEP_PARAMETERS)}")


def _positive_int(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got "
                        f"{type(value).__name__}")
    if value <= 0:
        raise ValueError(f"{name}: must be > 0, got {value}")
    return int(value)


def _check_budget(n, base, controller, horizon, chunk_size, executor,
                  memory_limit, arg):
    """Refuse, before any row is built, a sweep above its memory limit.

    The estimate (`mrac_control._memory.sweep_bytes`): the rows of the
    `n` runs, and a chunk of runs of `base`'s loop per worker.
    """
    base = paper_scenario() if base is None else base
    if not isinstance(base, Scenario):
        raise TypeError(f"base: expected a Scenario, got "
                        f"{type(base).__name__}")
    chunk = _positive_int(DEFAULT_CHUNK_SIZE if chunk_size is None
                          else chunk_size, "chunk_size")
    timepts = time_grid([base], horizon, None)
    try:
        plan = plan_runs([base], [controller], timepts)
    except (TypeError, ValueError) as exc:
        raise type(exc)(str(exc).replace("scenarios[0].", "base.", 1)) \
            from None
    # a process pool runs one chunk per worker at a time
    workers = getattr(executor, "_max_workers", None) or 1
    estimate = sweep_bytes(n, chunk, plan_bytes(plan, timepts.size), workers)
    check_memory(estimate, memory_limit, arg,
                 f"{n:,} runs ({SWEEP_ROW_BYTES / 1e3:.3g} kB of rows each, "
                 f"{timepts.size:,} time points, {min(n, chunk):,} runs a "
                 f"chunk x {workers} worker(s))",
                 "run fewer runs per call (several calls, or a checkpoint "
                 "file to resume), fewer time points (horizon), a smaller "
                 "chunk_size, or pass a larger memory_limit")


def _run(rows, base, controller, horizon, band, executor, chunk_size,
         progress, engine, rtol, atol, arg, guards=None, checkpoint=None,
         memory_limit=None, sampler=None):
    if base is None:
        base = paper_scenario()
    if not isinstance(base, Scenario):
        raise TypeError(f"base: expected a Scenario, got "
                        f"{type(base).__name__}")
    _check_names(rows, arg)
    band = as_positive_scalar(band, "band")
    guards = batch_guards(guards)
    rtol, atol, _, gain_bound, max_steps = check_options(
        rtol, atol, None, guards.gain_bound, guards.max_steps, "flag", engine,
        door="sweep" if arg == "grid" else "monte_carlo")
    chunk_size = _positive_int(DEFAULT_CHUNK_SIZE if chunk_size is None
                               else chunk_size, "chunk_size")
    if progress is not None and not isinstance(progress, bool):
        raise TypeError(f"progress: expected None or a bool, got "
                        f"{type(progress).__name__}")
    if executor is not None and not callable(getattr(executor, "submit",
                                                     None)):
        raise TypeError(f"executor: expected a concurrent.futures.Executor "
                        f"(with submit), got {type(executor).__name__}")
    clock = time.perf_counter()
    runs, controllers = [], []
    for i, row in enumerate(rows):
        values = {k: v for k, v in row.items() if k != "controller"}
        try:
            runs.append(scenario_variant(base, **values))
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{arg}[{i}].{exc}") from None
        controllers.append(row.get("controller", controller))
    timepts = time_grid(runs, horizon, None)
    fingerprint = None if checkpoint is None else sweep_fingerprint(
        "sweep" if arg == "grid" else "monte_carlo", rows, base, controller,
        timepts[-1], band, rtol, atol, gain_bound, max_steps, sampler or {},
        guards.bounds)
    # bad input fails here, not as error rows: every controller, one run
    seen = {}
    for i, ctl in enumerate(controllers):
        seen.setdefault(ctl if isinstance(ctl, str) else id(ctl), i)
    group_runs([runs[i] for i in seen.values()],
               [controllers[i] for i in seen.values()], timepts[:2])
    n = len(runs)
    starts = range(0, n, chunk_size)
    chunks = [list(range(s, min(s + chunk_size, n))) for s in starts]
    if progress is None:
        # One chunk is quick: no bar. Otherwise tqdm's disable=None shows
        # the bar only on a terminal.
        disable = True if len(chunks) == 1 else None
    else:
        disable = not progress
    with tqdm(total=n, unit="run", disable=disable, desc="sweep") as bar:
        done = run_chunks(
            chunks, _chunk_rows, timepts, rtol, atol, guards,
            engine, executor is None, band, memory_limit, executor=executor,
            checkpoint=checkpoint, progress=bar.update,
            fingerprint=fingerprint,
            chunk_args=lambda idx: ([runs[i] for i in idx],
                                    [controllers[i] for i in idx]))
    metrics = [_row_metrics(row) for row in done]
    failed = any(row.get(ERROR_COLUMN) for row in done)
    elapsed = time.perf_counter() - clock
    params = sorted({name for row in rows for name in row} - {"controller"},
                    key=list(SWEEP_PARAMETERS).index)
    records = []
    names = [c if isinstance(c, str) else c.name for c in controllers]
    for i, (row, name, values) in enumerate(zip(rows, names, metrics)):
        record = {"run": i}
        record.update({key: cell_value(row[key]) if key in row else None
                       for key in params})
        record["controller"] = name
        record.update(values)
        record["settled"] = values["settling_time"] is not None
        if not record["settled"]:
            # NaN, not None: the column stays float when no run settles.
            record["settling_time"] = math.nan
        records.append(record)
    frame = pd.DataFrame.from_records(
        records, columns=["run", *params, "controller", *METRIC_NAMES,
                          "settled", "diverged", "divergence",
                          *([ERROR_COLUMN] if failed else [])])
    frame.attrs.update({"elapsed": elapsed,
                        "runs_per_second": n / elapsed if elapsed else math.inf,
                        "engine": (engine if engine != "auto" else
                                   "compiled_dopri" if numba_available()
                                   else "generated"),
                        "horizon": float(timepts[-1]),
                        "band": band, "rtol": rtol, "atol": atol})
    return frame


def sweep(grid, base=None, *, controller="mrac", horizon=None, band=0.05,
          executor=None, chunk_size=None, progress=None, engine="auto",
          rtol=BATCH_RTOL, atol=BATCH_ATOL, guards=None, checkpoint=None,
          memory_limit=None):
    """Simulate every combination of a parameter grid.

    Each run is `scenario_variant` of `base` with one combination of
    values, simulated by `simulate_batch`'s integrator (per-run
    Dormand-Prince 5(4) error control) and summarised by
    `mrac_control.twr.metrics.tracking.metrics_from_arrays`.

    Parameters
    ----------
    grid : dict or list of dict
        Either parameter name -> sequence of values (the Cartesian
        product is simulated, the last name varying fastest), or one dict
        of parameter values per run. Names: `SWEEP_PARAMETERS`, e.g.
        ``heading_offset``, ``Q_scale``, ``x_a``, ``Q``, ``controller``.
    base : Scenario, optional
        The scenario the variants start from; default `paper_scenario()`.
    controller : str or IO system, optional
        Controller of the runs without a ``controller`` parameter
        (default ``'mrac'``; see `twr.simulate`).
    horizon : float, optional
        Horizon (s); default ``base.horizon``. Outputs every
        ``base.output_spacing``.
    band : float, optional
        Settling band of the position error (m), default 0.05.
    executor : concurrent.futures.Executor, optional
        Runs the chunks as tasks, e.g. a ``ProcessPoolExecutor`` or
        dask's ``Client.get_executor()``; default: in this process
        (numba's threads). The rows do not depend on it.
    chunk_size : int, optional
        Runs per task; default `DEFAULT_CHUNK_SIZE`.
    progress : bool, optional
        Show a tqdm progress bar; default: when there is more than one
        chunk (tqdm then still hides itself without a terminal).
    engine : {'auto', 'compiled_dopri', 'compiled', 'generated'}, optional
        See `simulate_batch`.
    rtol, atol : float, optional
        Tolerances, see `simulate_batch`.
    guards : mrac_control.Guards, optional
        What stops each run (``gain_bound``, ``bounds``, ``max_steps``),
        see `simulate_batch`; default ``Guards()``. A diverged run is a
        row flagged ``diverged`` whatever ``guards.on_divergence``; a
        number as ``max_wall_time`` or ``state_bound`` is refused.
    checkpoint : str or path-like, optional
        CSV (or ``.parquet``) file the finished rows of each chunk are
        written to as it finishes; a sweep re-run with the same file
        skips the runs it holds (see
        `mrac_control.engine.checkpoint.run_chunks`). The file records
        what its rows belong to (the grid and every run's parameters,
        `base`, `horizon`, `controller`, `band`, the tolerances, the
        guards'
        ``gain_bound`` and ``max_steps``, the package version): a call with anything else is
        refused with a `ValueError` naming each difference, never mixed
        with the file's rows (``chunk_size``, `executor`, `engine` and
        `progress` may change). A file that is not a readable checkpoint,
        or a path that cannot be written, is a `ValueError` naming the
        path. A run that raises becomes a row with an ``error`` column; a
        chunk whose process-pool worker died is retried once, then
        recorded as failed. Default None: no file.
    memory_limit : float, optional
        Bytes the sweep may use. The runs are simulated in chunks of
        `chunk_size` (a chunk's arrays are freed before the next), but
        every run keeps its rows until the DataFrame is built; before
        any row is built, the estimate

        .. math::

            N\\, b_\\mathrm{row} + w\\, \\min(N, c)\\, b_\\mathrm{run}

        (N runs, `mrac_control._memory.SWEEP_ROW_BYTES` of rows each, w
        workers of a process pool each holding c runs of `base`'s loop
        at `simulate_batch`'s estimate per run) is checked against it, and
        a sweep above it is refused with a `MemoryBudgetError` naming
        ``grid``; each chunk's batch is checked again. Default None: a
        quarter of the machine's physical memory.

    Returns
    -------
    pandas.DataFrame
        One row per run: ``run``, the swept parameters (arrays as
        tuples), ``controller``, the metrics (`METRIC_NAMES`;
        ``settling_time`` is NaN when the error never stays in the band),
        ``settled``, ``diverged`` and ``divergence`` (the message, or
        None); a diverged run's metrics are those up to its stop. ``frame.attrs`` holds ``elapsed`` (s),
        ``runs_per_second``, ``engine``, ``horizon``, ``band``, ``rtol``,
        ``atol``.

    Raises
    ------
    ValueError, TypeError
        For an unknown parameter, a bad value (``grid[i].<field>: ...``
        or ``scenarios[i].<field>: ...``) or a bad option.
    MemoryBudgetError
        A `ValueError`: the estimate is above `memory_limit`.

    Examples
    --------
    >>> from mrac_control import twr
    >>> frame = twr.sweeps.sweep({"heading_offset": [-0.5, 0.5],
    ...                        "Q_scale": [0.1, 1.0]}, horizon=5)
    >>> len(frame)
    4
    """
    memory_limit = as_memory_limit(memory_limit)
    _check_budget(_grid_size(grid), base, controller, horizon, chunk_size,
                  executor, memory_limit, "grid")
    rows = _grid_rows(grid)
    return _run(rows, base, controller, horizon, band, executor, chunk_size,
                progress, engine, rtol, atol, "grid", guards, checkpoint,
                memory_limit, {"grid": grid_description(grid)})


def monte_carlo(n, base=None, *, ranges=None, seed=None, controller="mrac",
                horizon=None, band=0.05, executor=None, chunk_size=None,
                progress=None, engine="auto", rtol=BATCH_RTOL,
                atol=BATCH_ATOL, guards=None, checkpoint=None,
                memory_limit=None):
    """Simulate runs with parameters drawn uniformly at random.

    Parameters
    ----------
    n : int
        Number of runs, > 0.
    base : Scenario, optional
        Default `paper_scenario()`.
    ranges : dict, optional
        Parameter name (of `SWEEP_PARAMETERS`, numeric ones) ->
        ``(low, high)``; each run draws every parameter from
        U(low, high). Default `DEFAULT_RANGES`: robot A up to 1 m off
        its base position in x and y and up to 90 deg off its heading.
    seed : int or numpy.random.Generator, optional
        Seed of `numpy.random.default_rng`; the draws do not depend on
        the executor or the chunking.
    controller : str or IO system, optional
        As in `sweep`.
    horizon : float, optional
        As in `sweep`.
    band : float, optional
        As in `sweep`.
    executor : concurrent.futures.Executor, optional
        As in `sweep`.
    chunk_size : int, optional
        As in `sweep`.
    progress : bool, optional
        As in `sweep`.
    engine : {'auto', 'compiled_dopri', 'compiled', 'generated'}, optional
        As in `sweep`.
    rtol, atol : float, optional
        As in `sweep`.
    guards : mrac_control.Guards, optional
        As in `sweep`.
    checkpoint : str or path-like, optional
        As in `sweep`; resume with the same `n`, `seed` and `ranges`
        (the draws do not depend on the chunking, so the skipped runs
        are the same runs). Another seed is refused (``seed: 0 there, 1
        here``); so is ``seed=None``, whose draws differ at every call.
    memory_limit : float, optional
        As in `sweep`; a Monte Carlo above it is refused, naming ``n``,
        before any draw.

    Returns
    -------
    pandas.DataFrame
        As `sweep`, with the drawn values as parameter columns.

    Raises
    ------
    ValueError, TypeError
        For a bad `n`, `ranges` (unknown name, ``low > high``, not
        finite), `seed` or option.
    MemoryBudgetError
        A `ValueError`: the estimate is above `memory_limit`.

    Notes
    -----
    When robot A of `base` has measurement noise, every run gets its own
    noise seed, drawn from the same generator after the parameters (a
    column ``robot.noise_seed``), so that the runs see independent noise.
    """
    n = _positive_int(n, "n")
    memory_limit = as_memory_limit(memory_limit)
    _check_budget(n, base, controller, horizon, chunk_size, executor,
                  memory_limit, "n")
    ranges = DEFAULT_RANGES if ranges is None else ranges
    if not isinstance(ranges, dict) or not ranges:
        raise TypeError("ranges: expected a non-empty dict name -> "
                        "(low, high)")
    try:
        rng = np.random.default_rng(seed)
    except (TypeError, ValueError) as exc:
        raise type(exc)(f"seed: expected None, an integer >= 0 or a "
                        f"numpy.random.Generator ({exc})") from None
    draws = {}
    for name, bounds in ranges.items():
        if name not in SWEEP_PARAMETERS or name == "controller":
            raise ValueError(f"ranges: unknown numeric parameter {name!r}; "
                             f"choose from {sorted(SWEEP_PARAMETERS)}")
        try:
            low, high = (float(b) for b in bounds)
        except (TypeError, ValueError):
            raise TypeError(f"ranges[{name!r}]: expected (low, high), got "
                            f"{bounds!r}") from None
        if not (np.isfinite(low) and np.isfinite(high)) or low > high:
            raise ValueError(f"ranges[{name!r}]: expected finite low <= "
                             f"high, got ({low}, {high})")
        draws[name] = rng.uniform(low, high, n)
    rows = [{name: float(values[i]) for name, values in draws.items()}
            for i in range(n)]
    sampler = {"n": n, "seed": seed_description(seed),
               "ranges": {name: [float(b) for b in ranges[name]]
                          for name in draws}}
    robot = getattr(base, "robot", None)
    if robot is not None and robot.noise() is not None \
            and "robot.noise_seed" not in ranges:
        seeds = rng.integers(0, 2 ** 31, n)
        for row, noise_seed in zip(rows, seeds):
            row["robot.noise_seed"] = int(noise_seed)
    return _run(rows, base, controller, horizon, band, executor, chunk_size,
                progress, engine, rtol, atol, "ranges", guards, checkpoint,
                memory_limit, sampler)
