"""Many scenarios through `twr.simulate`: the batch behind the same call."""

import inspect

from ..._validation import as_positive_scalar
from ...sim.engines import as_engine
from ...sim.response import as_guards
from ..run_cost import check_run_cost
from ..scenario import Scenario
from ..simulate import simulate as simulate_one
from .simulate import simulate_batch

__all__ = ["simulate_many", "MANY_ENGINES"]

#: The engines `twr.simulate` runs many scenarios on (the batch's).
MANY_ENGINES = ("auto", "compiled_dopri", "compiled", "generated")
# twr.simulate's options the batch has no counterpart of, with their
# defaults: given otherwise, they are refused.
_ONE_RUN_OPTIONS = {"sample_time": None, "delay": 0.0, "quantization": None,
                    "discretization": None}


def _cost_key(scenario, horizon):
    """What a run's cost estimate depends on, hashable (or None)."""
    key = (scenario.robot, scenario.horizon if horizon is None else horizon)
    try:
        hash(key)
    except TypeError:
        return None
    return key


def simulate_many(scenarios, *args, **kwargs):
    """Run `scenarios` on `mrac_control.twr.batch.simulate_batch`.

    Each run is integrated as `twr.simulate` integrates it alone, with
    the tolerances given (`twr.simulate`'s defaults, not the batch's):
    the same method, step control and output times.

    Parameters
    ----------
    scenarios : list or tuple of Scenario
        The runs (at least one).
    *args, **kwargs
        The other arguments of `twr.simulate`, with its defaults: the
        engine one of `MANY_ENGINES` (None: ``'auto'``), each run's cost
        estimate checked against ``time_limit`` as one run's is, the
        sampled options (``sample_time``, ``delay``, ``quantization``,
        ``discretization``) left at their defaults, ``guards`` without
        ``max_wall_time`` or ``state_bound`` (the batch refuses them).

    Returns
    -------
    mrac_control.twr.batch.BatchResponse
        ``.response(i)`` is run i as a `SimulationResponse`.
    """
    options = inspect.signature(simulate_one).bind(
        scenarios, *args, **kwargs)
    options.apply_defaults()
    options = dict(options.arguments)
    del options["scenario"]
    horizon, engine, guards, time_limit = (options.pop(name) for name in (
        "horizon", "engine", "guards", "time_limit"))
    if not scenarios:
        raise ValueError("scenario: an empty sequence of scenarios")
    engine = as_engine("auto" if engine is None else engine, MANY_ENGINES,
                       "twr.simulate with many scenarios", hints={
                           "python": "python-control runs one scenario at a "
                                     "time: call twr.simulate per scenario"})
    for name, default in _ONE_RUN_OPTIONS.items():
        value = options.pop(name)
        if not (value is default or (default is not None and value == default)):
            raise ValueError(f"{name}: the batch of many scenarios "
                             f"integrates continuous loops; run a sampled "
                             f"loop one scenario at a time")
    guards = as_guards(guards)
    if horizon is not None:
        horizon = as_positive_scalar(horizon, "horizon")
    costed = set()      # a run's cost follows from its robot and horizon
    for i, scenario in enumerate(scenarios):
        if not isinstance(scenario, Scenario):
            raise TypeError(f"scenario[{i}]: expected a Scenario, got "
                            f"{type(scenario).__name__}")
        key = _cost_key(scenario, horizon)
        if key is not None and key in costed:
            continue
        checked = scenario.check()
        check_run_cost(checked, checked.horizon if horizon is None
                       else horizon, method=options["method"],
                       max_steps=guards.max_steps,
                       engine="compiled" if engine != "generated"
                       else "generated", time_limit=time_limit)
        if key is not None:
            costed.add(key)
    return simulate_batch(list(scenarios), horizon, engine=engine,
                          guards=guards, **options)
