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
  over the horizon (``noise_spacing``), the limit of the output grid;
- a sampled (digital) loop of more than `MAX_SAMPLES` samples over the
  horizon (``sample_time``): it has no step budget, and each sample
  restarts the solver and reads the controller, about 6 ms on
  python-control (the paper's loop), so that `MAX_SAMPLES` is some two
  hours of computing, the longest sampled run the package starts
  (``sample_time=1e-5`` over the paper's 30 s asks for 3e6).

The sampled loop has no step budget either, so the bandwidth rule uses
`mrac_control.sim.guards.DEFAULT_MAX_STEPS` there (per sample, a loop
this stiff needs that many steps for every ``c / omega_c`` s).
"""

from .models.cascade import DynamicRobot
from .models.robot import RobotOptions
from .scenario import MAX_OUTPUT_POINTS
from .._memory import check_noise_grid
from .._validation import as_budget
from ..sim.guards import DEFAULT_MAX_STEPS

__all__ = ["check_run_cost", "EXPLICIT_STABILITY", "MAX_SAMPLES"]

#: Extent c of the stability region of the explicit methods along the
#: negative real axis (h |lambda| <= c): Dormand-Prince 5(4) (RK45, and
#: the compiled integrator of the batch) 3.31, Bogacki-Shampine 3(2)
#: (RK23) 2.51, DOP853 6.0 (Hairer & Wanner, Solving ODEs II, IV.2).
EXPLICIT_STABILITY = {"RK45": 3.31, "RK23": 2.51, "DOP853": 6.0}
#: Most samples of one sampled run (see the module's docstring).
MAX_SAMPLES = 1_000_000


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


def _check_noise(robot, horizon):
    noise = robot.noise()
    if noise is None:
        return
    # a grid above the memory limit is a MemoryBudgetError first (as
    # when the robot's block is built)
    check_noise_grid(float(horizon), robot.noise_spacing, noise.size, None,
                     "noise_spacing",
                     copies=3)
    points = horizon / float(robot.noise_spacing)
    if points > MAX_OUTPUT_POINTS:
        raise ValueError(
            f"noise_spacing: {robot.noise_spacing:g} s over horizon = "
            f"{horizon:g} s gives "
            f"{points:.3g} noise samples per channel, more than "
            f"{MAX_OUTPUT_POINTS:,} (a solver resolving them would take "
            f"hours); raise noise_spacing or shorten horizon")


def check_run_cost(scenario, horizon, *, method="RK45", max_steps="auto",
                   sample_time=None):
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

    Raises
    ------
    ValueError
        Naming ``bandwidth``, ``noise_spacing`` or ``sample_time``; see the
        module's docstring for the rules.
    """
    robot = scenario.robot
    max_steps = as_budget(max_steps, "max_steps", DEFAULT_MAX_STEPS,
                          integer=True)
    if isinstance(robot, RobotOptions):
        _check_noise(robot, horizon)
    if sample_time is not None:
        samples = horizon / float(sample_time)
        if samples > MAX_SAMPLES:
            raise ValueError(
                f"sample_time: {sample_time:g} s over horizon = {horizon:g} s "
                f"gives "
                f"{samples:.3g} samples, more than {MAX_SAMPLES:,} (each "
                f"restarts the solver, milliseconds each: the run would "
                f"take about {samples * 6e-3 / 3600:.2g} h); raise "
                f"sample_time or shorten horizon")
        max_steps = DEFAULT_MAX_STEPS
    if isinstance(robot, DynamicRobot):
        _check_bandwidth(robot, horizon, method, max_steps)
