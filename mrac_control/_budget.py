"""Time budgets: estimate a run's cost and refuse it before it starts.

As `mrac_control._memory` estimates the memory of a batch from its sizes,
a run estimates its computing time from the number of steps its set-up
asks for -- samples of a sampled controller (horizon / sample_time),
noise samples a solver must resolve (horizon / noise_spacing), physics
steps -- times the cost of one step (`SAMPLE_COST`, `NOISE_SAMPLE_COST`,
`PHYSICS_SAMPLE_COST`, `PHYSICS_STEP_COST`), and raises `TimeBudgetError`
when the estimate is above a limit: the keyword ``time_limit`` (seconds)
of `twr.simulate`, `twr.sampled.simulate_sampled` and
`twr.physics.simulate_physics`, by default `DEFAULT_TIME_LIMIT`.

The costs of one step were measured on a 2-core machine (2026) and
rounded down, so the estimate is a floor to within a factor of a few: a
refused run would take at least about that long. Raise ``time_limit`` to
run it anyway.
"""

from ._validation import as_positive_scalar

__all__ = ["TimeBudgetError", "DEFAULT_TIME_LIMIT", "SAMPLE_COST",
           "NOISE_SAMPLE_COST", "PHYSICS_SAMPLE_COST", "PHYSICS_STEP_COST",
           "as_time_limit", "format_seconds", "format_cost", "check_time"]

#: Default limit of the estimated computing time of one run (s): ten
#: minutes, 13 times the longest run of the package's studies (the
#: sample-time study's 30 s at 1 ms, 30,000 samples, about 45 s).
DEFAULT_TIME_LIMIT = 600.0
#: Seconds per sample of a sampled loop on python-control (each sample
#: restarts the solver and steps the controller): 0.8-1.4 ms measured
#: on the paper's scenario.
SAMPLE_COST = 1e-3
#: Seconds per noise sample of a continuous run with measurement noise,
#: by engine (a solver resolving the noise evaluates the loop about once
#: per sample): measured at noise_spacing = 1e-6 s (at 1e-4 s a sample
#: costs 3 to 7 times more).
NOISE_SAMPLE_COST = {"python": 1.5e-4, "generated": 8e-5, "compiled": 1.5e-5}
#: Seconds per sample of a physics run outside the engine (the
#: controller's step, about 0.1 ms, and the recording).
PHYSICS_SAMPLE_COST = 1e-4
#: Seconds per physics step, by engine (Bullet's Husky 80-250 us, MuJoCo
#: 20-30 us measured).
PHYSICS_STEP_COST = {"bullet": 8e-5, "mujoco": 2e-5}


class TimeBudgetError(ValueError):
    """A run would take longer than its time limit.

    A `ValueError` (a bad argument: the message starts with its name).

    Parameters
    ----------
    message : str
        Names the argument that makes the run long, the step count, the
        estimate and the limit.
    steps : float, optional
        The steps estimated.
    estimate, limit : float, optional
        Estimated time and limit, in seconds.
    """

    def __init__(self, message, steps=None, estimate=None, limit=None):
        super().__init__(message)
        self.steps, self.estimate, self.limit = steps, estimate, limit


def as_time_limit(value, name="time_limit"):
    """Return a limit in seconds: `value` (> 0), or the default for None."""
    if value is None:
        return DEFAULT_TIME_LIMIT
    return as_positive_scalar(value, name)


def format_seconds(seconds):
    """Return a duration as text, e.g. '42 s', '12 min', '5.2 h'."""
    if seconds >= 86400:
        return f"{seconds / 86400:.2g} days"
    if seconds >= 3600:
        return f"{seconds / 3600:.2g} h"
    if seconds >= 60:
        return f"{seconds / 60:.2g} min"
    return f"{seconds:.2g} s"


def format_cost(seconds):
    """Return the cost of one step as text, e.g. '1 ms', '150 us'."""
    if seconds >= 1:
        return f"{seconds:.3g} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.3g} ms"
    return f"{seconds * 1e6:.3g} us"


def check_time(steps, unit_cost, time_limit, name, what, advice,
               unit="step"):
    """Raise `TimeBudgetError` if `steps` x `unit_cost` exceeds the limit.

    Parameters
    ----------
    steps : float
        Steps the run asks for.
    unit_cost : float
        Seconds per step.
    time_limit : float or None
        The limit in seconds (None: `DEFAULT_TIME_LIMIT`).
    name : str
        The argument that makes the run long (the message starts with it).
    what : str
        What the steps are, e.g. ``'1e-05 s over horizon = 30 s gives
        3e+06 samples'``.
    advice : str
        How to make it fit.
    unit : str, optional
        What one step is, for the message (default ``'step'``).

    Returns
    -------
    float
        The estimate (s).
    """
    limit = as_time_limit(time_limit)
    estimate = steps * unit_cost
    if estimate > limit:
        raise TimeBudgetError(
            f"{name}: {what}, which would take at least about "
            f"{format_seconds(estimate)} ({format_cost(unit_cost)} a "
            f"{unit}), "
            f"over the time limit of {format_seconds(limit)} (time_limit = "
            f"{limit:g} s); {advice}, or pass a larger time_limit",
            steps, estimate, limit)
    return estimate
