"""Runs whose cost is known before they start, refused up front.

A step budget (``max_steps``) ends every stiff run, but on the
python-control engine a step of the robot's loop costs milliseconds, so
that a run which must spend the whole budget takes minutes before it
reports. Where the cost follows from the set-up alone, `check_run_cost`
refuses the run at once with a `ValueError` naming the argument that
makes it so:

- an inner velocity loop (`DynamicRobot`) of bandwidth omega_c puts a
  (double) pole at -omega_c; an explicit solver is stable only for
  steps h with :math:`h \\omega_c \\le c` (`EXPLICIT_STABILITY`: the
  extent of the method's stability region along the negative real
  axis), so it needs at least :math:`T_h \\omega_c / c` steps over a
  horizon :math:`T_h`; more than ``max_steps`` is refused (``bandwidth``). Implicit methods (Radau,
  BDF, LSODA) have no such limit and are not refused;
- a noise grid of more than `MAX_OUTPUT_POINTS` samples per channel
  over the horizon (``noise_spacing``), the limit of the output grid,
  or whose samples would take a solver resolving them longer than the
  time limit (``time_limit``, see `mrac_control._budget`: horizon /
  noise_spacing samples at `NOISE_SAMPLE_COST` of the engine);
- a sampled (digital) loop whose samples would take longer than the
  time limit (``sample_time``): it has no step budget, and each sample
  restarts the solver and reads the controller, about 1 ms on
  python-control (`SAMPLE_COST`), so that the default limit of 10
  minutes allows `MAX_SAMPLES` samples (``sample_time=1e-5`` over the
  paper's 30 s asks for 3e6, about an hour).

The sampled loop has no step budget either, so the bandwidth rule uses
`mrac_control.sim.guards.DEFAULT_MAX_STEPS` there (per sample, a loop
this stiff needs that many steps for every ``c / omega_c`` s).
"""

from .models.cascade import DynamicRobot
from .models.robot import RobotOptions
from .scenario import MAX_OUTPUT_POINTS
from .._budget import (DEFAULT_TIME_LIMIT, NOISE_SAMPLE_COST, SAMPLE_COST,
                       check_time)
from .._memory import check_noise_grid
from .._validation import as_budget, as_positive_scalar
from ..sim.guards import DEFAULT_MAX_STEPS

__all__ = ["check_run_cost", "EXPLICIT_STABILITY", "MAX_SAMPLES"]

#: Extent c of the stability region of the explicit methods along the
#: negative real axis (h |lambda| <= c): Dormand-Prince 5(4) (RK45, and
#: the compiled integrator of the batch) 3.31, Bogacki-Shampine 3(2)
#: (RK23) 2.51, DOP853 6.0 (Hairer & Wanner, Solving ODEs II, IV.2).
EXPLICIT_STABILITY = {"RK45": 3.31, "RK23": 2.51, "DOP853": 6.0}
#: Most samples of one sampled run within the default time limit.
MAX_SAMPLES = int(DEFAULT_TIME_LIMIT / SAMPLE_COST)


def _method_name(method):
    return method if isinstance(method, str) else getattr(method, "__name__",
                                                          "")


def _check_bandwidth(robot, horizon, method, max_steps):
    c = EXPLICIT_STABILITY.get(_method_name(method))
    if c is None or max_steps is None:
        return
    steps = horizon * float(robot.bandwidth) / c
    if steps > max_steps:
        raise ValueError(
            f"bandwidth: the inner loop's bandwidth {robot.bandwidth:g} "
            f"rad/s puts a pole near -{robot.bandwidth:g}; the explicit "
            f"{_method_name(method)} solver is stable only for steps below "
            f"{c:g} / {robot.bandwidth:g} s, so {horizon:g} s need at least "
            f"{steps:.3g} steps, more than max_steps = {max_steps:,}; lower "
            f"the bandwidth, shorten horizon, use an implicit method "
            f"(method='Radau' or 'LSODA') or raise "
            f"max_steps")


def _check_noise(robot, horizon, engine, time_limit):
    noise = robot.noise()
    if noise is None:
        return
    # a grid above the memory limit is a MemoryBudgetError first (as
    # when the robot's block is built)
    check_noise_grid(float(horizon), noise.spacing, noise.size, None,
                     "noise_spacing",
                     copies=3)
    points = horizon / float(noise.spacing)
    if points > MAX_OUTPUT_POINTS:
        raise ValueError(
            f"noise_spacing: {noise.spacing:g} s over horizon = "
            f"{horizon:g} s gives "
            f"{points:.3g} noise samples per channel, more than "
            f"{MAX_OUTPUT_POINTS:,} (a solver resolving them would take "
            f"hours); raise noise_spacing or shorten horizon")
    check_time(points, NOISE_SAMPLE_COST.get(engine, NOISE_SAMPLE_COST[
        "python"]), time_limit, "noise_spacing",
        f"{noise.spacing:g} s over horizon = {horizon:g} s gives "
        f"{points:.3g} noise samples per channel for the solver to resolve "
        f"on the {engine!r} engine", "raise noise_spacing, shorten horizon "
        "or use engine 'compiled'", unit="noise sample")


def check_run_cost(scenario, horizon, *, method="RK45", max_steps="auto",
                   sample_time=None, engine="python", time_limit=None):
    """Refuse a run whose cost is known to exceed its budget.

    Parameters
    ----------
    scenario : Scenario
        The checked scenario.
    horizon : float
        The horizon (s).
    method : str or OdeSolver subclass, optional
        The `scipy.integrate.solve_ivp` method the run uses (on every
        engine of `twr.simulate`; the batch's compiled integrator is
        ``'RK45'``'s Dormand-Prince pair). Default ``'RK45'``.
    max_steps : 'auto', int or None, optional
        The step budget (``'auto'``: `DEFAULT_MAX_STEPS`; None: none, and
        no bandwidth check). A sampled
        run (which has none) is checked against `DEFAULT_MAX_STEPS`.
    sample_time : float or None, optional
        The sample time of a sampled run (None: continuous).
    engine : {'python', 'generated', 'compiled'}, optional
        The engine of a continuous run (the cost of a noise sample).
        Default ``'python'``.
    time_limit : float, optional
        Limit of the estimated computing time (s); default
        `mrac_control._budget.DEFAULT_TIME_LIMIT` (600 s).

    Raises
    ------
    ValueError
        Naming ``bandwidth``, ``noise_spacing`` or ``sample_time``; see the
        module's docstring for the rules. Over the time limit: a
        `mrac_control._budget.TimeBudgetError` (a `ValueError`) with the
        step count and the estimate.
    """
    robot = scenario.robot
    max_steps = as_budget(max_steps, "max_steps", DEFAULT_MAX_STEPS,
                          integer=True)
    if time_limit is not None:
        time_limit = as_positive_scalar(time_limit, "time_limit")
    if isinstance(robot, RobotOptions):
        _check_noise(robot, horizon, "python" if sample_time is not None
                     else engine, time_limit)
    if sample_time is not None:
        samples = horizon / float(sample_time)
        check_time(samples, SAMPLE_COST, time_limit, "sample_time",
                   f"{sample_time:g} s over horizon = {horizon:g} s gives "
                   f"{samples:.3g} samples (each restarts the solver)",
                   "raise sample_time or shorten horizon", unit="sample")
        max_steps = DEFAULT_MAX_STEPS
    if isinstance(robot, DynamicRobot):
        _check_bandwidth(robot, horizon, method, max_steps)
