"""Where adaptation pays: controllers over a grid of robot uncertainty.

`uncertainty_study` runs each controller on the paper's scenario with
robot A changed by each entry of a grid: `RobotOptions` of the
kinematic robot (`uncertainty_grid`: slip per channel, wheel-radius
errors, mid-run steps of the ground, all with the same wheel-speed
limit) or a `DynamicRobot` (`dynamic_grid`: mass and inertia from 0.5x
to 3x and a mid-run payload, under a fixed-gain or an adaptive inner
velocity loop), and returns one row per (controller, case):
steady-state error, IAE after the change, peak wheel speed, peak
torque, diverged. `plot_uncertainty_study` draws the steady error
against slip, mass or inertia, one line per controller;
`uncertainty_table` formats the rows. The runs are integrated on the
engine asked for: `mrac_control.twr.simulate` run by run (on any of its
engines), or all runs of a controller together by
`mrac_control.twr.batch.simulate_batch` (``engine='compiled_dopri'``, the
package's compiled integrator, or ``'auto'``, that one when numba is
installed).
"""

import dataclasses
import math
import warnings

import numpy as np
import pandas as pd

from ..._validation import as_positive_scalar
from ..models.cascade import INNER_LOOPS, DynamicRobot
from ..models.dynamic import DynamicOptions
from ..models.robot import RobotOptions
from ..scenario import Scenario, paper_scenario
from ...sim.engines import as_engine
from ...sim.response import SIMULATE_ENGINES, Guards
from ..simulate import simulate, time_points
from ..batch.simulate import simulate_batch
from ..plots.responses import figure_and_axes

__all__ = ["uncertainty_study", "uncertainty_grid", "dynamic_grid",
           "uncertainty_metrics",
           "uncertainty_table", "plot_uncertainty_study", "STUDY_CONTROLLERS",
           "STUDY_WHEEL_LIMIT", "STUDY_COLUMNS", "STUDY_SIGNALS", "STEADY_WINDOW",
           "PLOT_CHANNELS"]

#: Controllers of the study: the paper's MRAC, its variants, the
#: static baselines and the baselines with integral action.
STUDY_CONTROLLERS = ("mrac", "mrac_bias", "mrac_feedforward", "mrac_matched",
                     "mrac_matched_bias", "lqr", "lqi", "place", "kanayama",
                     "kanayama_i")
#: Wheel-speed limit (rad/s) of every run: 10 m/s of wheel rim speed at
#: R = 0.1 m, enough to drive 2 m/s on a floor with slip 0.3.
STUDY_WHEEL_LIMIT = 100.0
#: Seconds at the end of a run over which the steady error is taken.
STEADY_WINDOW = 5.0
#: Columns of `uncertainty_table` and their headers.
STUDY_COLUMNS = {"case": "case", "controller": "controller",
                 "steady_error": "steady err [m]",
                 "iae_after": "IAE after change [m s]",
                 "peak_wheel_speed": "peak wheel [rad/s]",
                 "peak_torque": "peak torque [N m]",
                 "diverged": "diverged"}
#: Signals a runner returns per run (torques: NaN on a kinematic robot).
STUDY_SIGNALS = ("x_e", "y_e", "w_R", "w_L", "tau_R_applied",
                 "tau_L_applied")


def uncertainty_grid(slips=(0.3, 0.5, 0.8, 1.2, 1.5), step_time=10.0):
    """Return the default grid: case name -> (RobotOptions, t_change).

    Cases: ``nominal``; ``slip_u=k`` and ``slip_r=k`` (slip on one
    channel) for each k of `slips`; ``radius R/L=1.05/0.95`` and
    ``1.1/0.9`` (unequal wheels); ``step slip 0.5 @ t`` (a wet floor
    from `step_time` on) and ``step bias 0.1 @ t`` (a heading-rate bias
    of 0.1 rad/s from `step_time`). t_change is 0 for constant cases.

    Parameters
    ----------
    slips : sequence of float, optional
        The slips k of the one-channel cases.
    step_time : float, optional
        Time (s) of the mid-run steps, > 0. Default 10.

    Returns
    -------
    dict
        Case name -> (`RobotOptions` of robot A, t_change).
    """
    step_time = as_positive_scalar(step_time, "step_time")
    limit = {"max_wheel_speed": STUDY_WHEEL_LIMIT}
    grid = {"nominal": (RobotOptions(**limit), 0.0)}
    for k in slips:
        grid[f"slip_u={k:g}"] = (RobotOptions(slip=(k, 1.0), **limit), 0.0)
    for k in slips:
        grid[f"slip_r={k:g}"] = (RobotOptions(slip=(1.0, k), **limit), 0.0)
    for rho in ((1.05, 0.95), (1.1, 0.9)):
        grid[f"radius R/L={rho[0]:g}/{rho[1]:g}"] = (
            RobotOptions(radius_error=rho, **limit), 0.0)
    grid[f"step slip 0.5 @ {step_time:g}"] = (RobotOptions(
        schedule=((step_time, {"slip": 0.5}),), **limit), step_time)
    grid[f"step bias 0.1 @ {step_time:g}"] = (RobotOptions(
        schedule=((step_time, {"heading_bias": 0.1}),), **limit), step_time)
    return grid


def dynamic_grid(inner=INNER_LOOPS, factors=(0.5, 2.0, 3.0), step_time=10.0,
                 payload=3.0, nominal=None, bandwidth=20.0):
    """Return a grid of dynamic robots: case name -> (DynamicRobot, t).

    For each inner loop: ``<inner> nominal``; ``<inner> mass=kx`` and
    ``<inner> inertia=kx`` (the true mass or inertia k times the
    nominal from the start) for each k of `factors`; and ``<inner>
    payload Px @ t`` (mass and inertia P times nominal from
    `step_time` on). Every inner loop is designed for `nominal`, with
    the same bandwidth; no torque limit (each controller gets the same:
    none; the study reports the peak torque).

    Parameters
    ----------
    inner : sequence of {'pi', 'mrac'}, optional
        Inner loops; default both.
    factors : sequence of float, optional
        Mass and inertia factors, > 0. Default (0.5, 2, 3).
    step_time : float, optional
        Time of the payload change (s), > 0. Default 10.
    payload : float, optional
        Factor of the payload change, > 0. Default 3.
    nominal : DynamicOptions, optional
        Default `DynamicOptions()`.
    bandwidth : float, optional
        Inner-loop bandwidth (rad/s). Default 20.

    Returns
    -------
    dict
        Case name -> (DynamicRobot, t_change), for `uncertainty_study`.
    """
    nominal = DynamicOptions() if nominal is None else nominal
    if not isinstance(nominal, DynamicOptions):
        raise TypeError(f"nominal: expected a DynamicOptions, got "
                        f"{type(nominal).__name__}")
    step_time = as_positive_scalar(step_time, "step_time")
    payload = as_positive_scalar(payload, "payload")
    factors = [as_positive_scalar(k, "factors") for k in factors]
    inner = [inner] if isinstance(inner, str) else list(inner)
    m, inertia = nominal.mass, nominal.inertia
    grid = {}
    for loop in inner:
        def case(options, t_change=0.0):
            return (DynamicRobot(options, nominal=nominal, inner=loop,
                                 bandwidth=bandwidth), t_change)
        grid[f"{loop} nominal"] = case(nominal)
        for k in factors:
            grid[f"{loop} mass={k:g}x"] = case(
                dataclasses.replace(nominal, mass=k * m))
        for k in factors:
            grid[f"{loop} inertia={k:g}x"] = case(
                dataclasses.replace(nominal, inertia=k * inertia))
        grid[f"{loop} payload {payload:g}x @ {step_time:g}"] = case(
            dataclasses.replace(nominal, payload=(
                (step_time, payload * m, payload * inertia),)), step_time)
    return grid


def _peak(*signals):
    values = np.abs(np.concatenate([np.ravel(s) for s in signals]))
    values = values[np.isfinite(values)]
    return float(values.max()) if values.size else math.nan


def uncertainty_metrics(time, x_e, y_e, w_R, w_L, t_change=0.0,
                        tau_R=None, tau_L=None):
    """Return the study's metrics of one run from its signals.

    NaN entries (after a diverged run stopped) are dropped.

    Parameters
    ----------
    time : array_like, (nt,)
    x_e, y_e : array_like, (nt,)
        Posture error.
    w_R, w_L : array_like, (nt,)
        Wheel speeds (rad/s).
    t_change : float, optional
        Start of the IAE integral (s). Default 0.
    tau_R, tau_L : array_like, (nt,), optional
        Applied wheel torques of a dynamic robot.

    Returns
    -------
    dict
        ``steady_error`` (largest position error over the last
        `STEADY_WINDOW` s), ``iae_after`` (integral of the position
        error from `t_change` to the end, trapezoidal),
        ``peak_wheel_speed`` (largest |w_R|, |w_L|) and ``peak_torque``
        (largest |tau_R|, |tau_L|; NaN without torques).
    """
    time = np.asarray(time, dtype=float)
    err = np.hypot(x_e, y_e)
    ok = np.isfinite(err)
    time, err = time[ok], err[ok]
    torque = (math.nan if tau_R is None or tau_L is None
              else _peak(tau_R, tau_L))
    if time.size < 2:
        return {"steady_error": math.nan, "iae_after": math.nan,
                "peak_wheel_speed": math.nan, "peak_torque": torque}
    late = time >= time[-1] - STEADY_WINDOW
    after = time >= t_change
    return {"steady_error": float(err[late].max()),
            "iae_after": float(np.trapezoid(err[after], time[after])),
            "peak_wheel_speed": _peak(w_R, w_L), "peak_torque": torque}


#: Engines of `uncertainty_study`: those of `twr.simulate` (run by run),
#: then those it runs on `simulate_batch` (all runs of a controller
#: together).
STUDY_ENGINES = (*SIMULATE_ENGINES, "compiled_dopri", "auto")
#: The engines `uncertainty_study` runs on `simulate_batch`.
BATCH_PATH = ("compiled_dopri", "auto")
#: The guards of a study run: the defaults, a divergence flagged.
FLAG = Guards(on_divergence="flag")


def simulate_runs(runs, controller, horizon, engine="python"):
    """Integrate runs one by one with `twr.simulate` on `engine`.

    Returns
    -------
    dict
        ``time`` (nt,), the `STUDY_SIGNALS` (N, nt; NaN after a
        diverged run stopped, and where a robot has no such signal) and
        ``diverged`` (N,).
    """
    timepts = time_points(runs[0], horizon)
    out = {key: np.full((len(runs), timepts.size), np.nan)
           for key in STUDY_SIGNALS}
    diverged = np.zeros(len(runs), dtype=bool)
    for i, run in enumerate(runs):
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", "Unused output", UserWarning)
            response = simulate(run, horizon, controller=controller,
                                guards=FLAG, engine=engine)
        labels = list(response.output_labels)
        n = response.time.size
        for key in out:
            if key in labels:
                out[key][i, :n] = response.outputs[labels.index(key)]
        diverged[i] = bool(getattr(response, "diverged", False))
    return dict(out, time=timepts, diverged=diverged)


def batch_runs(runs, controller, horizon, parallel=True, engine="auto"):
    """Integrate the runs of one controller together with `simulate_batch`.

    Returns the dict `simulate_runs` returns (diverged runs flagged, NaN
    after their stop). `parallel` and `engine` are `simulate_batch`'s.
    """
    batch = simulate_batch(runs, horizon, controller=controller, guards=FLAG,
                           parallel=parallel, engine=engine)
    out = {key: batch.signal(key, missing=np.nan) for key in STUDY_SIGNALS}
    return dict(out, time=np.asarray(batch.time),
                diverged=np.asarray(batch.diverged, dtype=bool))


def controller_runs(runs, controller, horizon, engine, parallel=True):
    """Integrate one controller's runs on `engine`: the study's unit of work.

    A module-level function, so a process executor can pickle it;
    `parallel` is the batch's threads (off inside executor workers).
    """
    if engine in BATCH_PATH:
        return batch_runs(runs, controller, horizon, parallel, engine)
    return simulate_runs(runs, controller, horizon, engine)


def _check_engine(engine):
    as_engine(engine, STUDY_ENGINES, "uncertainty_study")


def _results(runs, controllers, horizon, engine, executor, progress):
    """Each controller's `controller_runs`, here or on `executor`, in order."""
    from tqdm import tqdm

    bar = dict(desc="uncertainty study", disable=not progress,
               total=len(controllers))
    if executor is None:
        for name in tqdm(controllers, **bar):
            yield controller_runs(runs, name, horizon, engine)
        return
    futures = [executor.submit(controller_runs, runs, name, horizon, engine,
                               False) for name in controllers]
    for future in tqdm(futures, **bar):
        yield future.result()


def uncertainty_study(controllers=STUDY_CONTROLLERS, grid=None, base=None,
                      horizon=30.0, *, engine="python", executor=None,
                      progress=False):
    """Run each controller over a grid of uncertain robots.

    Parameters
    ----------
    controllers : sequence of str, optional
        Names of `mrac_control.twr.CONTROLLERS`; default
        `STUDY_CONTROLLERS`.
    grid : dict, optional
        Case name -> (RobotOptions or DynamicRobot, t_change); default
        `uncertainty_grid()`; `dynamic_grid` gives the dynamic robot's
        cases (merge the dicts to run both).
    base : Scenario, optional
        The scenario every case changes; default `paper_scenario()`.
    horizon : float, optional
        Horizon (s); default 30.
    engine : {'python', 'generated', 'compiled', 'compiled_dopri', 'auto'}, optional
        ``'python'`` (default), ``'generated'``, ``'compiled'``: every
        run by `mrac_control.twr.simulate` on that engine;
        ``'compiled_dopri'`` and ``'auto'``: the runs of each controller
        together by `mrac_control.twr.batch.simulate_batch` on that
        engine (``'auto'``: the compiled integrator when numba is
        installed, else ``'generated'``), at its tolerances. The names
        of `mrac_control.sim.engines.ENGINES`; the same rows to the
        solvers' tolerance.
    executor : concurrent.futures.Executor, optional
        Runs each controller's runs as one task on it (a
        ``ProcessPoolExecutor``, dask's ``Client.get_executor()``);
        default: in this process. The same rows as without it; on the
        batch engine the workers do not start numba's threads.
    progress : bool, optional
        Show a progress bar over the controllers (tqdm). Default False.

    Returns
    -------
    pandas.DataFrame
        One row per (controller, case): ``case``, ``controller``,
        ``steady_error``, ``iae_after``, ``peak_wheel_speed``,
        ``peak_torque``, ``diverged``.

    Raises
    ------
    ValueError
        If a controller name is unknown, `grid` is empty, `horizon` is not
        positive or `engine` is unknown.
    TypeError
        If `executor` has no ``submit``.
    """
    from ..._validation import lookup
    from ..control.registry import CONTROLLERS

    horizon = as_positive_scalar(horizon, "horizon")
    base = paper_scenario() if base is None else base
    if not isinstance(base, Scenario):
        raise TypeError(f"base: expected a Scenario, got "
                        f"{type(base).__name__}")
    grid = uncertainty_grid() if grid is None else dict(grid)
    if not grid:
        raise ValueError("grid: needs at least one case")
    controllers = [controllers] if isinstance(controllers, str) \
        else list(controllers)
    for name in controllers:
        lookup(CONTROLLERS, name, "controllers")
    _check_engine(engine)
    if executor is not None and not callable(getattr(executor, "submit",
                                                     None)):
        raise TypeError(f"executor: expected a concurrent.futures.Executor "
                        f"(with submit), got {type(executor).__name__}")
    runs = [base.replace(robot=options, horizon=horizon)
            for options, _ in grid.values()]
    rows = []
    results = _results(runs, controllers, horizon, engine, executor, progress)
    for name, result in zip(controllers, results):
        for i, (case, (_, t_change)) in enumerate(grid.items()):
            x_e, y_e, w_R, w_L, tau_R, tau_L = (result[k][i]
                                                for k in STUDY_SIGNALS)
            metrics = uncertainty_metrics(result["time"], x_e, y_e, w_R, w_L,
                                          t_change, tau_R, tau_L)
            rows.append({"case": case, "controller": name, **metrics,
                         "diverged": bool(result["diverged"][i])})
    return pd.DataFrame(rows, columns=list(STUDY_COLUMNS))


def uncertainty_table(frame, metric="steady_error", digits=3):
    """Return the study as a markdown table, cases as rows.

    Parameters
    ----------
    frame : pandas.DataFrame
        From `uncertainty_study`.
    metric : str, optional
        The column shown, one per controller: ``'steady_error'``
        (default, m), ``'iae_after'``, ``'peak_wheel_speed'`` or
        ``'peak_torque'``; a diverged run shows ``div``.
    digits : int, optional
        Significant digits. Default 3.

    Returns
    -------
    str
        The markdown table.
    """
    if metric not in STUDY_COLUMNS or metric in ("case", "controller",
                                                 "diverged"):
        raise ValueError(f"metric: expected one of steady_error, iae_after, "
                         f"peak_wheel_speed, peak_torque; got {metric!r}")
    controllers = list(dict.fromkeys(frame["controller"]))
    cases = list(dict.fromkeys(frame["case"]))
    lines = ["| case | " + " | ".join(controllers) + " |",
             "|---" * (len(controllers) + 1) + "|"]
    for case in cases:
        cells = []
        for name in controllers:
            row = frame[(frame["case"] == case)
                        & (frame["controller"] == name)].iloc[0]
            cells.append("div" if row["diverged"]
                         else f"{row[metric]:.{digits}g}")
        lines.append(f"| {case} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


#: Channels `plot_uncertainty_study` draws: the slip of the kinematic
#: robot, the mass or inertia of the dynamic robot under either loop.
PLOT_CHANNELS = ("slip_u", "slip_r") + tuple(
    f"{loop} {what}" for what in ("mass", "inertia") for loop in INNER_LOOPS)


def _channel_points(rows, channel):
    """(factor, steady error) of the channel's cases, nominal at 1.

    Diverged runs are left out (their error is that of a stopped run).
    """
    nominal = ("nominal" if channel.startswith("slip")
               else f"{channel.split()[0]} nominal")
    points = []
    for _, row in rows.iterrows():
        if row["diverged"]:
            continue
        if row["case"] == nominal:
            points.append((1.0, row["steady_error"]))
        elif row["case"].startswith(channel + "="):
            points.append((float(row["case"].split("=")[1].rstrip("x")),
                           row["steady_error"]))
    return sorted(points)


#: Line styles and markers of `plot_uncertainty_study`, one pair per
#: controller (20 distinct pairs: 4 styles x 10 markers, lcm 20).
LINE_STYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "v", "D", "x", "P", "*", "<", ">")


def _line_style(index):
    """The (linestyle, marker) of the index-th controller."""
    return LINE_STYLES[index % len(LINE_STYLES)], MARKERS[index % len(MARKERS)]


def plot_uncertainty_study(frame, channel="slip_u", ax=None):
    """Plot the steady error against the uncertainty of one channel.

    Each controller has its own line style and hollow marker (besides
    its colour), so lines that overlap stay visible; the legend sits
    outside the axes, to their right, so it covers no data.

    Parameters
    ----------
    frame : pandas.DataFrame
        From `uncertainty_study`; the cases ``<channel>=k`` and the
        nominal case (k = 1) are drawn.
    channel : str, optional
        One of `PLOT_CHANNELS`: ``'slip_u'`` (default), ``'slip_r'``
        (`uncertainty_grid`), or ``'pi mass'``, ``'mrac inertia'``, ...
        (`dynamic_grid`).
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        Errors below 1e-6 m are drawn at 1e-6 m (the axis says so);
        diverged runs are not drawn: a controller's line has a gap there
        and its label names the diverged cases' count. Save it with
        ``bbox_inches="tight"`` to keep the legend in the image.
    """
    if channel not in PLOT_CHANNELS:
        raise ValueError(f"channel: expected one of {PLOT_CHANNELS}, got "
                         f"{channel!r}")
    fig, ax = figure_and_axes(ax, figsize=(6.5, 4))
    for index, name in enumerate(dict.fromkeys(frame["controller"])):
        rows = frame[frame["controller"] == name]
        points = _channel_points(rows, channel)
        lost = len(_channel_points(rows.assign(diverged=False), channel)) \
            - len(points)
        label = name if not lost else f"{name} ({lost} diverged)"
        if points:
            k, err = zip(*points)
            style, marker = _line_style(index)
            ax.plot(k, np.maximum(err, 1e-6), linestyle=style, marker=marker,
                    markerfacecolor="none", label=label)
    ax.set_yscale("log")
    ax.set_xlabel(f"{channel} (ground speed / commanded)"
                  if channel.startswith("slip")
                  else f"{channel} (true / nominal)")
    ax.set_ylabel(f"steady position error [m] (last {STEADY_WINDOW:g} s; "
                  f"floor 1e-6)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.02, 1.0),
              borderaxespad=0.0)
    return fig
