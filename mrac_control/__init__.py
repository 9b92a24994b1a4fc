"""Model reference adaptive control (MRAC) for python-control.

The generic MRAC layers (folders ``kernel``, ``blocks``, ``design``,
``sim`` and ``engine``) are re-exported at the top level:

- `reference_model` -- the reference model x_m' = Am x_m + Bm r (eq. 21);
- `lyapunov_matrix` -- P of Am^T P + P Am = -Q (eq. 32);
- `adaptive_law` -- the law u = -K1 x + K2 r with gain states (eqs. 39-43),
  with uncertainty features (`rbf`, `shl`, `external_features`,
  `custom_features`) and concurrent learning;
- the MRAC family (:doc:`/guide/mrac_family`): `indirect_adaptive_law`,
  `mit_rule_law`, `concurrent_learning` (recorded by `simulate`),
  `l1_adaptive_law`;
- `create_mrac_iosystem` -- law and closed loop around a plant;
- `simulate`, `Guards` -- the simulation service: any loop of blocks
  on the ``'python'``, ``'generated'`` or ``'compiled'`` engine, from
  each block's own initial state, with one set of guards; a loop with
  a concurrent-learning law records its stack as it runs;
  `SimulationResponse` -- what every simulation returns: python-control's
  response with what the run found out (divergence, scenario, samples,
  counts) as read-only data;
- `initial_state` -- a block's declared initial state (a law's initial
  gains), or a loop's, block by block (where `simulate` starts);
  `block_info` -- what a block declares beyond its parameters (sampling,
  concurrent-learning settings, the L1 predictor bound);
- `lyapunov_function` -- V of Sec. 3 along a response;
- `ideal_gains`, `matched_reference_model` -- the matching condition and
  reference models that satisfy it;
- `reference_model_report` -- poles, P and the decay bound of a model;
- `sigma_modification`, `e_modification`, `projection`, `dead_zone` --
  robust modifications of the law (``adaptive_law(...,
  modification=...)``, module `mrac_control.blocks.modifications`);
- `DivergenceError` -- what a guard raises: when and which signal
  diverged, and the response up to there;
- `MemoryBudgetError` -- a batch, sweep or noise grid refused before it
  allocates more than its ``memory_limit``;
- `discretize_law` -- a sampled version of a continuous law (also
  ``adaptive_law(..., dt=Ts)``, ``reference_model(..., dt=Ts)``);
- `sampled_system`, `SampledSystem` -- a continuous plant under a
  discrete controller through a zero-order hold, with delay and
  quantisation (the sampled mode of `simulate`);
- `draw_block_diagram`, `connection_table` -- the blocks of a loop and
  the signals between them, drawn and as data.

Subpackages: `mrac_control.twr` (the two-wheeled robot application,
with its batch, sweeps, studies, metrics and plots), `mrac_control.cli`
and `mrac_control.examples` (the Rohrs counterexample and other
benchmarks).

The docstring examples assume::

  >>> import numpy as np
  >>> import control as ct
  >>> import mrac_control as mc
"""

import importlib as _importlib

#: Where each public name lives: it is imported on first use (PEP 562),
#: so ``import mrac_control`` loads neither python-control nor numpy,
#: numba, pandas or matplotlib.
_LAZY = {
    "adaptive_law": ".blocks.law",
    "DISCRETIZATIONS": ".blocks.discrete",
    "discretize_law": ".blocks.discrete",
    "ConcurrentLearning": ".blocks.concurrent",
    "HistoryStack": ".blocks.concurrent",
    "concurrent_learning": ".blocks.concurrent",
    "DivergenceError": ".sim.guards",
    "MemoryBudgetError": "._memory",
    "Features": ".blocks.features",
    "custom_features": ".blocks.features",
    "external_features": ".blocks.features",
    "rbf": ".blocks.features",
    "gain_labels": ".blocks.gain_packing",
    "gain_layout": ".blocks.gains",
    "indirect_adaptive_law": ".blocks.indirect",
    "gain_trajectories": ".blocks.gains",
    "pack_gains": ".blocks.gain_packing",
    "unpack_gains": ".blocks.gain_packing",
    "l1_adaptive_law": ".blocks.l1",
    "lyapunov_function": ".design.lyapunov",
    "IdealGains": ".design.matching",
    "MatchedModel": ".design.matching",
    "MatchingWarning": ".design.matching",
    "check_matching": ".design.matching",
    "ideal_gains": ".design.matching",
    "matched_reference_model": ".design.matching",
    "mit_rule_law": ".blocks.mit_rule",
    "Modification": ".blocks.modifications",
    "dead_zone": ".blocks.modifications",
    "e_modification": ".blocks.modifications",
    "projection": ".blocks.modifications",
    "sigma_modification": ".blocks.modifications",
    "create_mrac_iosystem": ".sim.loop",
    "initial_state": ".blocks.gains",
    "block_info": ".blocks.gains",
    "lyapunov_matrix": ".blocks.refmodel",
    "reference_model": ".blocks.refmodel",
    "ReferenceModelReport": ".design.report",
    "reference_model_report": ".design.report",
    "ENGINES": ".sim.response",
    "Guards": ".sim.response",
    "simulate": ".sim.response",
    "SimulationResponse": ".sim.results",
    "sampled_system": ".sim.sampled",
    "SampledSystem": ".sim.sampled",
    "connection_table": ".sim.diagram",
    "draw_block_diagram": ".sim.diagram",
    "SHLFeatures": ".blocks.shl",
    "shl": ".blocks.shl",
}

#: The subpackages, imported on first use too (``mrac_control.twr``).
_SUBPACKAGES = ("blocks", "cli", "design", "engine", "examples", "kernel",
                "sim", "twr")

__all__ = [
    "adaptive_law", "gain_labels", "gain_layout", "gain_trajectories", "pack_gains",
    "unpack_gains", "lyapunov_function", "create_mrac_iosystem",
    "initial_state", "block_info", "lyapunov_matrix", "reference_model",
    "IdealGains", "MatchedModel", "MatchingWarning", "check_matching",
    "ideal_gains", "matched_reference_model", "ReferenceModelReport",
    "reference_model_report",
    "DivergenceError", "MemoryBudgetError",
    "Modification", "dead_zone",
    "e_modification", "projection", "sigma_modification",
    "DISCRETIZATIONS", "discretize_law", "sampled_system", "SampledSystem",
    "Features", "rbf", "external_features", "custom_features",
    "indirect_adaptive_law", "mit_rule_law", "ConcurrentLearning",
    "HistoryStack", "concurrent_learning", "l1_adaptive_law", "shl",
    "SHLFeatures", "simulate", "Guards", "ENGINES", "SimulationResponse",
    "draw_block_diagram", "connection_table",
]


def __getattr__(name):
    if name == "__version__":
        from ._package import package_version
        value = package_version()
    elif name in _LAZY:
        value = getattr(_importlib.import_module(_LAZY[name], __name__), name)
    elif name in _SUBPACKAGES:
        value = _importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__) | set(_SUBPACKAGES))
