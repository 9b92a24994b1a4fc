"""The controllers on physics robots: robots x engines x cases.

`physics_study` drives each controller (by name, with each inner loop)
on each robot description (`mrac_control.twr.physics.Robot`) in each
physics engine, on each case of `STUDY_CASES`, every run built for and
clipped to the robot's own limits, and tabulates, run by run, what a
user of a real robot asks: how close it ends (late mean and late
maximum of the position error), the IAE, how often the command sat at
a limit, the largest tilt, whether it flipped or diverged, and the
turning efficiency an adaptive inner loop learned next to the one
measured in the same run. With ``check_convergence=True`` each run is
repeated at half the engine's physics step, and a run whose late error
moves by more than `CONVERGENCE_RTOL` (or `CONVERGENCE_ATOL`) is marked
unconverged: its numbers belong to the physics step, not to the robot.
`side_by_side` puts the engines' late errors next to each other and
`target_table` judges the MRAC family against the best static law per
case. The runs need the engines' extras; importing this module does
not.
"""

import math
import time as _time

import numpy as np
import pandas as pd

from ..._validation import as_positive_scalar, as_vector, lookup
from ..control.registry import CONTROLLERS
from ..models.limits import CommandLimits
from .physics_cases import STUDY_CASES as STUDY_CASES
from .physics_cases import StudyCase as StudyCase
from .physics_cases import study_trajectory as study_trajectory

__all__ = ["physics_study", "physics_metrics", "side_by_side", "target_table",
           "StudyCase", "STUDY_CASES", "study_trajectory"]

#: Controllers of the study by default: every key of
#: `mrac_control.twr.CONTROLLERS` but ``'mrac_saturation'``, whose
#: reference model needs the wheel-speed limit of a model robot.
STUDY_CONTROLLERS = tuple(name for name in CONTROLLERS
                          if name != "mrac_saturation")
#: Inner loops of the study by default: none, PI, adaptive.
STUDY_INNER_LOOPS = ("none", "pi", "adaptive")
#: The shipped robots by name (factories of `mrac_control.twr.physics`).
STUDY_ROBOTS = ("husky", "caster")

#: A run is converged when halving the physics step moves its late
#: maximum error by at most this fraction ...
CONVERGENCE_RTOL = 0.2
#: ... or by at most this much (m).
CONVERGENCE_ATOL = 1e-3

#: Smallest applied turn rate (rad/s) at which the turning efficiency
#: r / r_a of a sample is read (below it the ratio is noise).
EFFICIENCY_MIN_TURN = 0.05


#: Columns of the table of `physics_study`.
STUDY_COLUMNS = (
    "robot", "engine", "controller", "inner_loop", "case", "late_error",
    "late_max_error", "iae", "at_limit", "max_tilt", "flipped", "diverged",
    "learned_efficiency", "measured_efficiency", "efficiency_tracking",
    "time_step", "converged", "late_max_error_half_step", "cpu_time")


def _limits(response):
    """The robot's (speed, turn-rate) limits of a physics response."""
    geometry = response.info.get("geometry")
    if hasattr(geometry, "max_speed"):
        return geometry.max_speed, geometry.max_turn_rate
    robot = response.info["robot"]
    return robot.max_speed, robot.max_turn_rate


def physics_metrics(response, late_fraction=0.25):
    """Return the study's numbers of one physics-engine response.

    With :math:`d = \\sqrt{x_e^2 + y_e^2}` the true position error at
    the samples :math:`t_k`, the late samples those with :math:`t_k \\ge
    (1 - f)\\, t_{end}` (f = `late_fraction`), :math:`(u_d, r_d)` the
    outer controller's demand before clipping and :math:`(u_a, r_a)` the
    command sent:

    - ``late_error``, ``late_max_error``: mean and maximum of d over the
      late samples [m];
    - ``iae``: :math:`\\int d\\, dt`, trapezoidal [m s];
    - ``peak_u``, ``peak_r``: largest :math:`|u_d|`, :math:`|r_d|`;
    - ``at_limit``: fraction of the samples with the demand beyond a
      limit or the command at one;
    - ``max_tilt``: largest tilt of the body from upright (rad; NaN for
      a response without ``tilt``);
    - ``flipped``, ``diverged``: the response's flags;
    - ``measured_efficiency``: mean over the late samples of the turning
      efficiency :math:`\\eta_k = r_{k+1} / r_{a,k}` (the turn rate at the
      next sample over the command applied from this one), where
      :math:`|r_{a,k}| \\ge` `EFFICIENCY_MIN_TURN` (NaN if none);
    - ``learned_efficiency``: the adaptive inner loop's
      :math:`\\hat\\Lambda_r` over the same samples (NaN without it), and
      ``efficiency_tracking`` the mean of
      :math:`|\\hat\\Lambda_{r,k} - \\eta_k| / |\\eta_k|`.

    Parameters
    ----------
    response : SimulationResponse
        Of `mrac_control.twr.physics.simulate_physics` (or
        `mrac_control.twr.bullet.simulate_bullet`).
    late_fraction : float, optional
        In (0, 1]. Default 0.25 (the last quarter).

    Returns
    -------
    dict
        The keys above, plain Python numbers and bools.

    Raises
    ------
    ValueError
        If `late_fraction` is not in (0, 1].
    """
    late_fraction = as_positive_scalar(late_fraction, "late_fraction")
    if late_fraction > 1.0:
        raise ValueError(f"late_fraction: at most 1, got {late_fraction}")
    out = response.outputs
    time = np.asarray(response.time, float)
    d = np.hypot(out["x_e"], out["y_e"])
    late = time >= time[-1] * (1.0 - late_fraction)
    u_max, r_max = _limits(response)
    u_d, r_d, u_a, r_a = (np.abs(np.asarray(out[k], float))
                          for k in ("u_demand", "r_demand", "u_a", "r_a"))
    at = 1.0 - 1e-12
    beyond = ((u_d > u_max) | (r_d > r_max) | (u_a >= at * u_max)
              | (r_a >= at * r_max))
    applied = np.asarray(out["r_a_applied"], float)[:-1]
    turned = np.asarray(out["r_a_true"], float)[1:]
    window = late[:-1] & (np.abs(applied) >= EFFICIENCY_MIN_TURN)
    eta = turned[window] / applied[window]
    nan = float("nan")
    learned = tracking = nan
    if "Lambda_r" in response.output_labels and eta.size:
        estimate = np.asarray(out["Lambda_r"], float)[:-1][window]
        learned = float(np.mean(estimate))
        tracking = float(np.mean(np.abs(estimate - eta) / np.abs(eta)))
    return {"late_error": float(np.mean(d[late])),
            "late_max_error": float(np.max(d[late])),
            "iae": float(np.trapezoid(d, time)),
            "peak_u": float(u_d.max()), "peak_r": float(r_d.max()),
            "at_limit": float(np.mean(beyond)),
            "max_tilt": (float(np.max(out["tilt"]))
                         if "tilt" in response.output_labels else nan),
            "flipped": bool(response.info["flipped"]),
            "diverged": bool(response.diverged),
            "learned_efficiency": learned,
            "measured_efficiency": float(np.mean(eta)) if eta.size else nan,
            "efficiency_tracking": tracking}


def _robot(value):
    """A `Robot` from a shipped robot's name or a `Robot`."""
    from ..physics import Robot, caster_robot, husky

    if isinstance(value, Robot):
        return value
    if not isinstance(value, str):
        raise TypeError(f"robots: expected names or Robot descriptions, got "
                        f"{type(value).__name__}")
    factory = {"husky": husky, "caster": caster_robot}
    return lookup(factory, value, "robots")()


def _run(spec):
    """One run of the study: its row of numbers."""
    from ..physics import PhysicsOptions, simulate_physics

    (robot, engine, controller, inner, case_name, case, horizon,
     sample_time, offset, design_limits, time_step) = spec
    trajectory = study_trajectory(case, robot.max_speed)
    Ts = case.sample_time or sample_time
    options = PhysicsOptions(
        time_step=time_step, position_noise=case.noise[0],
        heading_noise=case.noise[1], velocity_noise=case.noise[2],
        friction_change=(None if case.friction_factor is None else
                         (case.friction_time * horizon,
                          case.friction_factor * (robot.friction or 1.0))))
    start = _time.process_time()
    response = simulate_physics(
        controller, trajectory, horizon, robot=robot, engine=engine,
        sample_time=Ts, offset=offset, options=options,
        inner_loop=None if inner == "none" else inner,
        design_limits=design_limits)
    cpu = _time.process_time() - start
    return {"robot": robot.name, "engine": engine,
            "controller": controller, "inner_loop": inner, "case": case_name,
            **physics_metrics(response),
            "time_step": float(response.info["time_step"]),
            "cpu_time": cpu}


def _converged(row, half):
    """Whether halving the physics step left the late max error alone."""
    a, b = row["late_max_error"], half["late_max_error"]
    if row["diverged"] or half["diverged"]:
        return bool(row["diverged"] == half["diverged"])
    if not (math.isfinite(a) and math.isfinite(b)):
        return False
    return bool(abs(a - b) <= max(CONVERGENCE_ATOL,
                                  CONVERGENCE_RTOL * max(a, b)))


def _check(spec):
    """A run and its repeat at half the physics step, as one row."""
    row = _run(spec)
    half = _run(spec[:-1] + (0.5 * row["time_step"],))
    row["late_max_error_half_step"] = half["late_max_error"]
    row["converged"] = _converged(row, half)
    row["cpu_time"] += half["cpu_time"]
    return row


def _names(value, registry, name):
    """A tuple of distinct keys of `registry`, checked."""
    names = (value,) if isinstance(value, str) else tuple(value)
    if not names:
        raise ValueError(f"{name}: needs at least one name")
    for key in names:
        if not isinstance(key, str):
            raise TypeError(f"{name}: expected names (str), got "
                            f"{type(key).__name__}")
        lookup(registry, key, name)
    return tuple(dict.fromkeys(names))


def _resolved(robots, engines):
    """Each (robot, engine) with the robot's limits and mass resolved."""
    from ..physics import robot_geometry

    pairs = []
    for robot in robots:
        for engine in engines:
            geometry = robot_geometry(robot, engine=engine)
            pairs.append((robot.replace(max_speed=geometry.max_speed,
                                        max_turn_rate=geometry.max_turn_rate),
                          engine, geometry.total_mass))
    return pairs


def physics_study(robots=("husky",), engines=("bullet",), controllers=None,
                  cases=None, horizon=40.0, *, inner_loops=STUDY_INNER_LOOPS,
                  sample_time=0.02, offset=(0.0, -1.0, 0.0),
                  check_convergence=False, design_limits=None, executor=None,
                  progress=True):
    """Compare controllers on physics robots, at their limits.

    Each controller (by name, sampled at `sample_time`, built for the
    robot's limits), with each inner loop, drives each robot in each
    engine on each case for `horizon` seconds, started `offset` from the
    path's start; each run gives one row of `physics_metrics`.

    Parameters
    ----------
    robots : sequence of str or Robot, optional
        Names of `STUDY_ROBOTS` (``'husky'``, ``'caster'``) or robot
        descriptions of one's own. Default the Husky.
    engines : sequence of {'bullet', 'mujoco'}, optional
        Default Bullet.
    controllers : sequence of str, optional
        Keys of `mrac_control.twr.CONTROLLERS`; default
        `STUDY_CONTROLLERS`.
    cases : sequence of str, optional
        Keys of `STUDY_CASES`; default all.
    horizon : float, optional
        Horizon (s), > 0. Default 40.
    inner_loops : sequence of str, optional
        Of ``'none'``, ``'pi'``, ``'adaptive'``. Default all three.
    sample_time : float, optional
        Sample time (s) of the cases that do not set their own. Default
        0.02.
    offset : sequence of 3 floats, optional
        Start offset (m, m, rad). Default 1 m to the right.
    check_convergence : bool, optional
        Repeat every run at half the physics step and fill ``converged``
        and ``late_max_error_half_step`` (twice the cost). Default False
        (``converged`` is then NaN).
    design_limits : dict, optional
        Fields of `CommandLimits` to change on each robot's limits, the
        limits the controllers are built for (e.g. ``{'hold_gains':
        'outward'}``; see `mrac_control.twr.physics.simulate_physics`).
        Default None: the robots' own.
    executor : concurrent.futures.Executor, optional
        Runs go through ``executor.map`` (one engine instance per run).
    progress : bool, optional
        Show a progress bar (tqdm, on stderr). Default True.

    Returns
    -------
    pandas.DataFrame
        One row per run, columns `STUDY_COLUMNS`.

    Raises
    ------
    ValueError, TypeError
        For an unknown robot, engine, controller, inner loop or case, or
        a bad horizon, sample time or offset.
    """
    from tqdm import tqdm

    from ..physics import PHYSICS_ENGINES

    engines = _names(engines, dict.fromkeys(PHYSICS_ENGINES), "engines")
    robots = tuple(_robot(r) for r in ((robots,) if isinstance(
        robots, str) else robots))
    if not robots:
        raise ValueError("robots: needs at least one robot")
    controllers = STUDY_CONTROLLERS if controllers is None else _names(
        controllers, CONTROLLERS, "controllers")
    if "mrac_saturation" in controllers:
        raise ValueError("controllers: 'mrac_saturation' needs a model "
                         "robot's wheel-speed limit, not a physics robot")
    cases = tuple(STUDY_CASES) if cases is None else _names(
        cases, STUDY_CASES, "cases")
    inner_loops = _names(inner_loops, dict.fromkeys(STUDY_INNER_LOOPS),
                         "inner_loops")
    horizon = as_positive_scalar(horizon, "horizon")
    sample_time = as_positive_scalar(sample_time, "sample_time")
    offset = tuple(float(v) for v in as_vector(offset, "offset", 3))
    if design_limits is not None:
        if not isinstance(design_limits, dict):
            raise TypeError(f"design_limits: expected a dict of "
                            f"CommandLimits fields, got "
                            f"{type(design_limits).__name__}")
        from ..physics.run import _design_limits
        _design_limits(design_limits, CommandLimits(1.0, 1.0))   # check
    specs = []
    for robot, engine, mass in _resolved(robots, engines):
        for name in cases:
            case = STUDY_CASES[name]
            payload = case.payload_of(robot.name, mass)
            runner_robot = robot.replace(payload=robot.payload + payload)
            specs += [(runner_robot, engine, controller, inner, name, case,
                       horizon, sample_time, offset, design_limits, None)
                      for controller in controllers for inner in inner_loops]
    work = _check if check_convergence else _run
    runner = map if executor is None else executor.map
    rows = list(tqdm(runner(work, specs), total=len(specs),
                     desc="physics study", disable=not progress))
    frame = pd.DataFrame(rows, columns=list(STUDY_COLUMNS))
    if not check_convergence:
        frame["converged"] = np.nan
    return frame


def side_by_side(table, value="late_max_error", ratio=2.0, floor=1e-3):
    """Return the engines' results next to each other.

    Parameters
    ----------
    table : pandas.DataFrame
        Of `physics_study` with two or more engines.
    value : str, optional
        The column to compare. Default ``'late_max_error'``.
    ratio : float, optional
        Flag the rows whose engines differ by more than this factor
        (default 2).
    floor : float, optional
        Values below it count as it (default 1e-3 m): two errors under a
        millimetre do not differ.

    Returns
    -------
    pandas.DataFrame
        One row per (robot, controller, inner loop, case), a column per
        engine, ``ratio`` (largest over smallest, each at least `floor`)
        and ``differs``.
    """
    wide = table.pivot_table(index=["robot", "controller", "inner_loop",
                                    "case"], columns="engine", values=value,
                             aggfunc="first")
    values = np.maximum(wide.to_numpy(float), floor)
    wide["ratio"] = np.nanmax(values, axis=1) / np.nanmin(values, axis=1)
    wide["differs"] = wide["ratio"] > ratio
    return wide.reset_index()


def _is_mrac(name):
    return name.startswith("mrac")


def target_table(table, target=0.01, factor=1.5, floor=1e-3):
    """Judge the MRAC family against the target, case by case.

    For each robot, engine and case: the best static configuration
    (controller and inner loop, not MRAC, converged and not diverged)
    and its late maximum error s; the allowed error
    :math:`\\min(\\text{target}, \\max(\\text{factor}\\, s,
    \\text{floor}))`; the best MRAC-family configuration and its error m;
    ``met`` when m is at most the allowed error, and ``missed_by`` m
    over the allowed error.

    Parameters
    ----------
    table : pandas.DataFrame
        Of `physics_study`.
    target : float, optional
        The late max error every case must reach (m). Default 0.01.
    factor : float, optional
        How far behind the best static configuration MRAC may be.
        Default 1.5.
    floor : float, optional
        Below this (m) any error is good enough. Default 1e-3.

    Returns
    -------
    pandas.DataFrame
        One row per (robot, engine, case).
    """
    rows = []
    usable = table[~table["diverged"].astype(bool)
                   & table["converged"].ne(False)]
    for (robot, engine, case), group in usable.groupby(
            ["robot", "engine", "case"], sort=False):
        family = group["controller"].map(_is_mrac)
        static, mrac = group[~family], group[family]
        if static.empty or mrac.empty:
            continue
        best_s = static.loc[static["late_max_error"].idxmin()]
        best_m = mrac.loc[mrac["late_max_error"].idxmin()]
        allowed = min(target, max(factor * best_s["late_max_error"], floor))
        rows.append({
            "robot": robot, "engine": engine, "case": case,
            "best_static": f"{best_s['controller']}+{best_s['inner_loop']}",
            "static_error": best_s["late_max_error"],
            "best_mrac": f"{best_m['controller']}+{best_m['inner_loop']}",
            "mrac_error": best_m["late_max_error"], "allowed": allowed,
            "met": bool(best_m["late_max_error"] <= allowed),
            "missed_by": best_m["late_max_error"] / allowed})
    return pd.DataFrame(rows)
