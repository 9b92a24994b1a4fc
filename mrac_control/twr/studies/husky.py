"""What the Bullet Husky does with a command: its efficiencies.

A skid-steer robot commanded :math:`(u_c, r_c)` through the nominal
wheel map moves at :math:`(u, r)` with :math:`u \\approx u_c` but
:math:`r` a fraction of :math:`r_c` (its wheels slide sideways to turn).
`husky_efficiency` measures both ratios, the forward and the turning
efficiency,

.. math::

    \\eta_u = \\frac{u}{u_c}, \\qquad \\eta_r = \\frac{r}{r_c},

in open-loop runs of `mrac_control.twr.bullet.simulate_bullet` (the
body velocities averaged over a window after the start), for a grid of
commands and initial headings. The heading matters in Bullet: its two
friction directions per contact are solved separately, along the world
axes, so the friction a sliding wheel meets, and with it the turning
efficiency, varies with the heading modulo 90 degrees (bullet3 issue
2590). `fit_husky_options` turns the table into the `RobotOptions`
(wheel radius, track width, slip) of the realistic robot;
`plot_husky_efficiency` draws it; `husky_prediction` compares the
closed-loop errors of the Husky and of that model. Needs the ``bullet``
extra.
"""

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from scipy.integrate import trapezoid

from ..._validation import as_positive_scalar, as_vector, check_keywords
from ..bullet import HeldCommand, husky_geometry, simulate_bullet
from ..bullet import as_husky_options
from ..models.robot import RobotOptions
from ..trajectories import straight_line

__all__ = ["husky_efficiency", "fit_husky_options", "plot_husky_efficiency",
           "husky_prediction", "EFFICIENCY_COLUMNS", "PREDICTION_COLUMNS"]

#: Columns of the table of `husky_efficiency`.
EFFICIENCY_COLUMNS = ("u_command", "r_command", "heading", "window_heading",
                      "u", "r", "forward_efficiency", "turning_efficiency",
                      "flipped")


def _measure(case):
    """One open-loop run: the mean body velocities over the window."""
    u_c, r_c, heading, hold, window, Ts, robot = case
    run = simulate_bullet(HeldCommand(u_c, r_c, Ts),
                          straight_line(heading=heading, duration=hold),
                          horizon=hold, robot=robot)
    late = run.time >= hold - window
    u = float(np.mean(run.outputs["u_a_true"][late]))
    r = float(np.mean(run.outputs["r_a_true"][late]))
    psi = float(np.mean(run.outputs["psi_a_true"][late]))
    return {"u_command": u_c, "r_command": r_c, "heading": heading,
            "window_heading": psi % (np.pi / 2), "u": u, "r": r,
            "forward_efficiency": u / u_c if u_c else np.nan,
            "turning_efficiency": r / r_c if r_c else np.nan,
            "flipped": bool(run.info["flipped"])}


def husky_efficiency(speeds=(0.2, 0.4, 0.6, 0.8, 1.0),
                     turn_rates=(0.25, 0.5, 1.0, 2.0),
                     headings=(0.0, np.pi / 8, np.pi / 4, 3 * np.pi / 8), *,
                     hold=0.6, window=0.3, sample_time=0.02, robot=None,
                     executor=None, progress=False):
    """Measure the Husky's forward and turning efficiency, open loop.

    For each commanded pair :math:`(u_c, r_c)` and initial heading the
    Husky starts at rest, the command is held for `hold` seconds, and
    the body velocities :math:`(u, r)` (Bullet's base velocity in the
    body frame) are averaged over the last `window` seconds:
    :math:`\\eta_u = u / u_c`, :math:`\\eta_r = r / r_c` (NaN where the
    command is 0). A short hold keeps the heading near its initial
    value, so each row belongs to one heading: ``window_heading`` is
    the mean heading over the window, modulo 90 degrees (Bullet's period).

    Parameters
    ----------
    speeds : sequence of float, optional
        Commanded forward speeds u_c (m/s), each finite; within the
        robot's limit. Default 0.2 to 1.0.
    turn_rates : sequence of float, optional
        Commanded turn rates r_c (rad/s); within the limit. Default
        0.25 to 2.0.
    headings : sequence of float, optional
        Initial headings (rad). Default four over one period (90 deg).
    hold : float, optional
        Length of each run (s), > 0. Default 0.6.
    window : float, optional
        Averaging window at the end of each run (s), in (0, hold].
        Default 0.3 (the wheels reach their speeds in well under 0.3 s).
    sample_time : float, optional
        Sample time of the held command (s). Default 0.02.
    robot : HuskyOptions, optional
        Default ``HuskyOptions()``.
    executor : concurrent.futures.Executor, optional
        Runs go through ``executor.map`` (each its own Bullet client);
        default one after another.
    progress : bool, optional
        Show a progress bar (tqdm). Default False.

    Returns
    -------
    pandas.DataFrame
        One row per (u_c, r_c, heading), columns `EFFICIENCY_COLUMNS`.

    Raises
    ------
    ValueError
        If a command exceeds the robot's limits, a grid is empty, or
        `hold`, `window` are not as above.
    """
    from tqdm import tqdm

    robot = as_husky_options(robot)
    speeds = as_vector(speeds, "speeds")
    turn_rates = as_vector(turn_rates, "turn_rates")
    headings = as_vector(headings, "headings")
    for name, grid, limit in (("speeds", speeds, robot.max_speed),
                              ("turn_rates", turn_rates, robot.max_turn_rate)):
        if not grid.size:
            raise ValueError(f"{name}: needs at least one value")
        if np.any(np.abs(grid) > limit):
            raise ValueError(f"{name}: beyond the robot's limit {limit:g}, "
                             f"got {grid.tolist()}")
    hold = as_positive_scalar(hold, "hold")
    window = as_positive_scalar(window, "window")
    if window > hold:
        raise ValueError(f"window: at most hold = {hold:g} s, got {window}")
    cases = [(float(u), float(r), float(h), hold, window, sample_time,
              robot)
             for u in speeds for r in turn_rates for h in headings]
    runner = map if executor is None else executor.map
    rows = list(tqdm(runner(_measure, cases), total=len(cases),
                     desc="husky efficiency", disable=not progress))
    return pd.DataFrame(rows, columns=list(EFFICIENCY_COLUMNS))


def fit_husky_options(table, robot=None, **options):
    """Fit the realistic robot's `RobotOptions` to the Husky's table.

    The wheel radius and track width are the Husky's (read from its URDF,
    `mrac_control.twr.bullet.husky_geometry`); the slip
    :math:`(\\kappa_u, \\kappa_r)` is the least-squares constant ratio of
    achieved to commanded velocity over the table's rows,

    .. math::

        \\kappa_u = \\frac{\\sum u\\,u_c}{\\sum u_c^2}, \\qquad
        \\kappa_r = \\frac{\\sum r\\,r_c}{\\sum r_c^2}.

    One constant per channel: the Husky's efficiencies change with the
    command and the heading (the table's spread), which a constant slip
    cannot follow.

    Parameters
    ----------
    table : pandas.DataFrame
        From `husky_efficiency`.
    robot : HuskyOptions, optional
        The robot the table was measured on (its URDF is read).
    **options
        Further `RobotOptions` fields (e.g. ``max_wheel_speed``).

    Returns
    -------
    RobotOptions
        With ``wheel_radius``, ``track_width`` and ``slip`` set.

    Raises
    ------
    ValueError
        If the table lacks a column or has no non-zero command.
    TypeError
        For a keyword that is not a further `RobotOptions` field.
    """
    check_keywords(options, [f.name for f in dataclasses.fields(RobotOptions)
                             if f.name not in ("wheel_radius", "track_width",
                                               "slip")], "fit_husky_options")
    missing = [c for c in ("u_command", "r_command", "u", "r")
               if c not in getattr(table, "columns", ())]
    if missing:
        raise ValueError(f"table: missing the columns {missing}; use the "
                         f"table of husky_efficiency")
    slip = []
    for asked, achieved in (("u_command", "u"), ("r_command", "r")):
        c, m = (np.asarray(table[k], float) for k in (asked, achieved))
        if not np.any(c):
            raise ValueError(f"table: no non-zero {asked}")
        slip.append(float(c @ m / (c @ c)))
    g = husky_geometry(robot)
    return RobotOptions(wheel_radius=g.wheel_radius,
                        track_width=g.track_width, slip=tuple(slip),
                        **options)


def plot_husky_efficiency(table, fig=None):
    """Plot the turning and forward efficiency against the heading.

    Two panels, one line per commanded turn rate (the mean over the
    commanded speeds, with a band from the smallest to the largest):
    the turning efficiency r / r_c and the forward efficiency u / u_c,
    against the mean heading over the averaging window (modulo 90
    degrees, in degrees).

    Parameters
    ----------
    table : pandas.DataFrame
        From `husky_efficiency`.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (it is cleared); a new one when omitted.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, not shown.

    Raises
    ------
    ValueError
        If `table` lacks the columns of `husky_efficiency`.
    """
    missing = [c for c in EFFICIENCY_COLUMNS
               if c not in getattr(table, "columns", ())]
    if missing:
        raise ValueError(f"table: missing the columns {missing}; use the "
                         f"table of husky_efficiency")
    if fig is None:
        fig = plt.figure(figsize=(10, 4))
    else:
        fig.clear()
    axes = fig.subplots(1, 2, sharex=True)
    for ax, column, label in (
            (axes[0], "turning_efficiency", "turning efficiency r / r_c"),
            (axes[1], "forward_efficiency", "forward efficiency u / u_c")):
        for r_c, rows in table.groupby("r_command"):
            by = rows.groupby("heading")
            stats = by[column].agg(["mean", "min", "max"])
            stats["at"] = np.degrees(by["window_heading"].mean())
            stats = stats.sort_values("at")
            degrees = stats["at"].to_numpy()
            line, = ax.plot(degrees, stats["mean"], marker="o",
                            label=f"r_c = {r_c:g} rad/s")
            ax.fill_between(degrees, stats["min"], stats["max"],
                            color=line.get_color(), alpha=0.15)
        ax.set_xlabel("heading mod 90 [deg] (band: over commanded speeds)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylim(bottom=0.0)
    axes[0].legend(fontsize="small")
    fig.suptitle("Bullet Husky, open loop: what it does with a command")
    return fig


#: Columns of the table of `husky_prediction`.
PREDICTION_COLUMNS = ("controller", "bullet_late_error", "model_late_error",
                      "bullet_iae", "model_iae", "bullet_flipped",
                      "model_diverged")


def _late_error(response, late_fraction):
    """Mean position error over the last fraction of the run, and IAE."""
    time = np.asarray(response.time)
    d = np.hypot(response.outputs["x_e"], response.outputs["y_e"])
    late = time >= time[-1] * (1.0 - late_fraction)
    return float(np.mean(d[late])), float(trapezoid(d, time))


def husky_prediction(controllers=("kanayama", "mrac", "lqr"), trajectory=None,
                     horizon=40.0, *, options=None, offset=(0.0, -1.0, 0.0),
                     sample_time=0.02, robot=None, late_fraction=0.25,
                     progress=False):
    """Compare the Bullet Husky with the realistic robot fitted to it.

    Each controller runs twice on the same trajectory, start offset and
    sample time: on the Bullet Husky (`simulate_bullet`) and on the
    realistic robot of `options` (``twr.simulate(...,
    sample_time=sample_time)``),
    e.g. the `fit_husky_options` of a `husky_efficiency` table. The
    realistic robot has no command limits (only the wheel-speed limit of
    its options), the Husky clips to its own.

    Parameters
    ----------
    controllers : sequence of str, optional
        Names of `mrac_control.twr.CONTROLLERS`. Default Kanayama, MRAC
        and LQR.
    trajectory : Trajectory, optional
        Default the 4 m circle at 0.8 m/s.
    horizon : float, optional
        Horizon (s), > 0. Default 40.
    options : RobotOptions, optional
        The model; default the Husky's R and b with the slip fitted to
        the default `husky_efficiency` grid, (0.96, 0.37).
    offset : sequence of 3 floats, optional
        Start offset of robot A (m, m, rad). Default 1 m to the right.
    sample_time : float, optional
        Sample time (s), > 0. Default 0.02.
    robot : HuskyOptions, optional
        The Bullet robot. Default ``HuskyOptions()``.
    late_fraction : float, optional
        The late error is the mean position error over this last
        fraction of the horizon, in (0, 1]. Default 0.25.
    progress : bool, optional
        Show a progress bar (tqdm). Default False.

    Returns
    -------
    pandas.DataFrame
        One row per controller, columns `PREDICTION_COLUMNS`: late error
        [m] and IAE [m s] of each robot, whether the Husky flipped and
        whether the model's run diverged.

    Raises
    ------
    ValueError
        For an unknown controller, a bad horizon or fraction.
    """
    from tqdm import tqdm

    from ..._validation import lookup
    from ..control.registry import CONTROLLERS
    from ...sim.response import Guards
    from ..simulate import simulate
    from ..trajectories import circle
    from ..trajectory_scenario import trajectory_scenario

    trajectory = circle(radius=4.0, speed=0.8) if trajectory is None \
        else trajectory
    horizon = as_positive_scalar(horizon, "horizon")
    late_fraction = as_positive_scalar(late_fraction, "late_fraction")
    if late_fraction > 1.0:
        raise ValueError(f"late_fraction: at most 1, got {late_fraction}")
    controllers = [controllers] if isinstance(controllers, str) \
        else list(controllers)
    for name in controllers:
        lookup(CONTROLLERS, name, "controllers")
    if options is None:
        g = husky_geometry(robot)
        options = RobotOptions(wheel_radius=g.wheel_radius,
                               track_width=g.track_width, slip=(0.96, 0.37))
    scenario = trajectory_scenario(trajectory, offset=offset,
                                   horizon=horizon, robot=options)
    rows = []
    for name in tqdm(controllers, desc="husky prediction",
                     disable=not progress):
        bullet = simulate_bullet(name, trajectory, horizon,
                                 sample_time=sample_time, robot=robot,
                                 design_limits=False,
                                 offset=offset)
        model = simulate(scenario, controller=name, sample_time=sample_time,
                         guards=Guards(on_divergence="flag"))
        rows.append({"controller": name,
                     **dict(zip(("bullet_late_error", "bullet_iae"),
                                _late_error(bullet, late_fraction))),
                     **dict(zip(("model_late_error", "model_iae"),
                                _late_error(model, late_fraction))),
                     "bullet_flipped": bool(bullet.info["flipped"]),
                     "model_diverged": bool(model.diverged)})
    return pd.DataFrame(rows, columns=list(PREDICTION_COLUMNS))
