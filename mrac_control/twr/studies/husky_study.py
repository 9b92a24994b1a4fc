"""The controllers compared on the Bullet Husky, at its limits.

`husky_study` runs each controller on each named trajectory with
`mrac_control.twr.bullet.simulate_bullet`, with no inner velocity loop,
the PI one and the adaptive one, each controller built for the Husky's
limits, and tabulates what a user of a real robot asks first: how close
it ends, how much the controller asked for, how often that was beyond
the robot's limits (and so clipped), whether the robot flipped, and, for
the adaptive inner loop, the turning efficiency it learned next to the
one measured in the same run. `husky_metrics`
gives the same numbers for one response. The runs need the ``bullet``
extra; importing this module does not (the command line lists its
names without loading Bullet).
"""

import pandas as pd

from ..._validation import as_positive_scalar, as_sample_time, as_vector
from ..control.registry import CONTROLLERS
from ..trajectories import circle, figure_eight
from .physics_study import EFFICIENCY_MIN_TURN, _names, physics_metrics

__all__ = ["husky_study", "husky_metrics", "HUSKY_CONTROLLERS",
           "HUSKY_TRAJECTORIES", "HUSKY_INNER_LOOPS", "STUDY_COLUMNS",
           "EFFICIENCY_MIN_TURN"]

#: Controllers `husky_study` runs by default: every key of
#: `mrac_control.twr.CONTROLLERS` but ``'mrac_saturation'``, whose
#: reference model needs the wheel-speed limit of a realistic robot.
HUSKY_CONTROLLERS = tuple(name for name in CONTROLLERS
                          if name != "mrac_saturation")

#: The trajectories of `husky_study` by name, with their parameters:
#: the 4 m circle at 0.8 m/s, and the figure eight of half-sizes 4 m x 2
#: m and period 40 s (peak speed 0.889 m/s, peak turn rate 0.498 rad/s,
#: within the Husky's 1.0 m/s and 2.0 rad/s).
HUSKY_TRAJECTORIES = {
    "circle": {"factory": "circle", "radius": 4.0, "speed": 0.8},
    "figure-eight": {"factory": "figure_eight", "half_width": 4.0,
                     "half_height": 2.0, "period": 40.0},
}

#: Columns of the table of `husky_study` (after ``controller`` and
#: ``trajectory``, those of `husky_metrics`).
STUDY_COLUMNS = ("controller", "inner_loop", "trajectory", "late_error",
                 "iae", "peak_u", "peak_r", "at_limit", "flipped", "diverged",
                 "learned_efficiency", "measured_efficiency",
                 "efficiency_tracking")


#: Inner loops of `husky_study` by default: none, PI, adaptive.
HUSKY_INNER_LOOPS = ("none", "pi", "adaptive")

_FACTORIES = {"circle": circle, "figure_eight": figure_eight}


def _trajectory(name):
    """The `Trajectory` of a key of `HUSKY_TRAJECTORIES`."""
    spec = dict(HUSKY_TRAJECTORIES[name])
    return _FACTORIES[spec.pop("factory")](**spec)


def husky_metrics(response, late_fraction=0.25):
    """Return the study's numbers of one `simulate_bullet` response.

    With :math:`d = \\sqrt{x_e^2 + y_e^2}` the true position error at
    the samples :math:`t_k`, :math:`(u_d, r_d)` the demand of the outer
    controller before any clipping (``u_demand, r_demand``) and
    :math:`(u_a, r_a)` the command sent to the robot:

    - ``late_error``: mean of d over the samples with
      :math:`t_k \\ge (1 - f)\\, t_{end}` (f = `late_fraction`) [m];
    - ``iae``: :math:`\\int |d|\\, dt`, trapezoidal [m s];
    - ``peak_u``, ``peak_r``: largest :math:`|u_d|`, :math:`|r_d|`;
    - ``at_limit``: fraction of the samples at which the demand is
      beyond a limit (:math:`|u_d| > u_{max}` or :math:`|r_d| >
      r_{max}`) or the command sits at one (an inner loop asking for
      more than the limit): the controller needed more than the robot
      allows;
    - ``flipped``, ``diverged``: the response's flags (``info['flipped']``
      and ``diverged``);
    - ``measured_efficiency``: mean over the late samples of the
      turning efficiency :math:`\\eta_k = r_{k+1} / r_{a,k}`, the turn
      rate measured at the next sample over the command applied from
      this one (held over the sample), at the samples with
      :math:`|r_{a,k}| \\ge` `EFFICIENCY_MIN_TURN` (NaN if none);
    - ``learned_efficiency``: mean of the adaptive inner loop's
      :math:`\\hat\\Lambda_r` (``Lambda_r``) over the same samples (NaN
      without that loop);
    - ``efficiency_tracking``: mean of :math:`|\\hat\\Lambda_{r,k} -
      \\eta_k| / |\\eta_k|` over them: how closely the learned value
      follows the efficiency sample by sample (NaN without the loop).

    Parameters
    ----------
    response : SimulationResponse
        From `mrac_control.twr.bullet.simulate_bullet`.
    late_fraction : float, optional
        In (0, 1]. Default 0.25 (the last quarter of the run).

    Returns
    -------
    dict
        The keys above, plain Python numbers and bools.

    Raises
    ------
    ValueError
        If `late_fraction` is not in (0, 1].
    """
    metrics = physics_metrics(response, late_fraction)
    return {key: metrics[key] for key in STUDY_COLUMNS[3:]}


def _run(case):
    """One (controller, trajectory) run: its row, and the response."""
    from ..bullet import simulate_bullet

    name, inner, trajectory, T, Ts, robot, offset, design_limits = case
    response = simulate_bullet(name, _trajectory(trajectory), T,
                               sample_time=Ts,
                               robot=robot, offset=offset,
                               inner_loop=None if inner == "none" else inner,
                               design_limits=design_limits)
    return {"controller": name, "inner_loop": inner, "trajectory": trajectory,
            **husky_metrics(response)}, response


def _row(case):
    """One run's row only (a response does not pickle)."""
    return _run(case)[0]


def husky_study(controllers=None, trajectories=("circle", "figure-eight"),
                horizon=40.0, *, inner_loops=HUSKY_INNER_LOOPS,
                sample_time=0.02, robot=None,
                offset=(0.0, -1.0, 0.0), design_limits=True, executor=None,
                progress=True, return_responses=False):
    """Compare controllers on the Bullet Husky, at its limits.

    Each controller (by name, sampled at `sample_time`), with each inner
    loop, drives the Husky on each trajectory for `horizon` seconds,
    started `offset` from the trajectory's start, built for the limits
    of `robot` (see `mrac_control.twr.models.limits`) and clipped to
    them; each run gives one row of `husky_metrics`.

    Parameters
    ----------
    controllers : sequence of str, optional
        Keys of `mrac_control.twr.CONTROLLERS`. Default
        `HUSKY_CONTROLLERS`: all of them but ``'mrac_saturation'``, which
        needs a realistic robot's wheel-speed limit and cannot run on the
        Husky.
    trajectories : sequence of str, optional
        Keys of `HUSKY_TRAJECTORIES`: ``'circle'`` (radius 4 m, 0.8 m/s)
        and ``'figure-eight'`` (4 m x 2 m half-sizes, period 40 s).
        Default both.
    horizon : float, optional
        Horizon (s), > 0, at least one sample. Default 40.
    inner_loops : sequence of str, optional
        Keys of `HUSKY_INNER_LOOPS`: ``'none'``, ``'pi'`` and
        ``'adaptive'`` (see `mrac_control.twr.control.inner_loop`, with its
        default gains). Default all three.
    sample_time : float, optional
        Sample time (s), > 0. Default 0.02.
    robot : HuskyOptions, optional
        Limits and options of the Husky. Default ``HuskyOptions()``
        (1.0 m/s, 2.0 rad/s).
    offset : sequence of 3 floats, optional
        Start offset of the Husky (m, m, rad). Default 1 m to the right.
    design_limits : bool or CommandLimits, optional
        Build the controllers for the robot's limits (default True), for
        the given `mrac_control.twr.CommandLimits` (e.g. with
        ``shield=True``), or without (False; the robot clips all the
        same); see `mrac_control.twr.bullet.simulate_bullet`.
    executor : concurrent.futures.Executor, optional
        Runs go through ``executor.map`` (each its own Bullet client,
        returning its row of numbers); default one after another.
    progress : bool, optional
        Show a progress bar (tqdm, on stderr). Default True.
    return_responses : bool, optional
        Also return the responses, ``{(controller, trajectory):
        TimeResponseData}``; only without an executor (responses do not
        pickle). Default False.

    Returns
    -------
    pandas.DataFrame
        One row per (controller, inner loop, trajectory), columns
        `STUDY_COLUMNS`; and the dict of responses, ``{(controller,
        inner_loop, trajectory): TimeResponseData}``, when
        `return_responses` is True.

    Raises
    ------
    ValueError
        For an unknown or ``'mrac_saturation'`` controller, an unknown
        trajectory, a bad horizon, sample time or offset, or
        `return_responses` with an executor.
    TypeError
        For a name that is not a string.

    Examples
    --------
    >>> from mrac_control.twr.studies.husky_study import husky_study
    >>> table = husky_study(["kanayama"], ["circle"], horizon=1.0,
    ...                     inner_loops=["none"], progress=False)
    >>> list(table["controller"]), bool(table["flipped"][0])
    (['kanayama'], False)
    """
    from tqdm import tqdm

    from ..bullet import as_husky_options

    controllers = HUSKY_CONTROLLERS if controllers is None else _names(
        controllers, CONTROLLERS, "controllers")
    if "mrac_saturation" in controllers:
        raise ValueError("controllers: 'mrac_saturation' needs a realistic "
                         "robot's wheel-speed limit, not the Husky")
    trajectories = _names(trajectories, HUSKY_TRAJECTORIES, "trajectories")
    inner_loops = _names(inner_loops, dict.fromkeys(HUSKY_INNER_LOOPS),
                         "inner_loops")
    T = as_positive_scalar(horizon, "horizon")
    Ts = as_sample_time(sample_time, "sample_time", allow_continuous=False)
    if T < Ts:
        raise ValueError(f"horizon: shorter than one sample (sample_time = "
                         f"{Ts:g} s), got {T:g}")
    robot = as_husky_options(robot)
    offset = tuple(float(v) for v in as_vector(offset, "offset", 3))
    if return_responses and executor is not None:
        raise ValueError("return_responses: only without an executor "
                         "(responses do not pickle)")
    cases = [(name, inner, path, T, Ts, robot, offset, design_limits)
             for path in trajectories for name in controllers
             for inner in inner_loops]
    runner = map if executor is None else executor.map
    results = list(tqdm(runner(_run if return_responses else _row, cases),
                        total=len(cases), desc="husky study",
                        disable=not progress))
    rows = [r[0] for r in results] if return_responses else results
    frame = pd.DataFrame(rows, columns=list(STUDY_COLUMNS))
    if not return_responses:
        return frame
    return frame, {(row["controller"], row["inner_loop"], row["trajectory"]):
                   response for row, response in results}
