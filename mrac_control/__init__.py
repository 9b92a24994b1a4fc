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
- `sampled_response` -- a continuous plant under a discrete controller
  through a zero-order hold, with delay and quantisation;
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

from importlib import metadata as _metadata

from .blocks.law import adaptive_law as adaptive_law
from .blocks.discrete import DISCRETIZATIONS as DISCRETIZATIONS
from .blocks.discrete import discretize_law as discretize_law
from .blocks.concurrent import ConcurrentLearning as ConcurrentLearning
from .blocks.concurrent import HistoryStack as HistoryStack
from .blocks.concurrent import concurrent_learning as concurrent_learning
from .sim.guards import DivergenceError as DivergenceError
from ._memory import MemoryBudgetError as MemoryBudgetError
from .blocks.features import Features as Features
from .blocks.features import custom_features as custom_features
from .blocks.features import external_features as external_features
from .blocks.features import rbf as rbf
from .blocks.gains import gain_labels as gain_labels
from .blocks.gains import gain_layout as gain_layout
from .blocks.indirect import indirect_adaptive_law as indirect_adaptive_law
from .blocks.gains import gain_trajectories as gain_trajectories
from .blocks.gains import pack_gains as pack_gains
from .blocks.gains import unpack_gains as unpack_gains
from .blocks.l1 import l1_adaptive_law as l1_adaptive_law
from .design.lyapunov import lyapunov_function as lyapunov_function
from .design.matching import IdealGains as IdealGains
from .design.matching import MatchedModel as MatchedModel
from .design.matching import MatchingWarning as MatchingWarning
from .design.matching import check_matching as check_matching
from .design.matching import ideal_gains as ideal_gains
from .design.matching import matched_reference_model as matched_reference_model
from .blocks.mit_rule import mit_rule_law as mit_rule_law
from .blocks.modifications import Modification as Modification
from .blocks.modifications import dead_zone as dead_zone
from .blocks.modifications import e_modification as e_modification
from .blocks.modifications import projection as projection
from .blocks.modifications import sigma_modification as sigma_modification
from .sim.loop import create_mrac_iosystem as create_mrac_iosystem
from .blocks.gains import initial_state as initial_state
from .blocks.refmodel import lyapunov_matrix as lyapunov_matrix
from .blocks.refmodel import reference_model as reference_model
from .design.report import ReferenceModelReport as ReferenceModelReport
from .design.report import reference_model_report as reference_model_report
from .sim.response import ENGINES as ENGINES
from .sim.response import Guards as Guards
from .sim.response import simulate as simulate
from .sim.results import SimulationResponse as SimulationResponse
from .sim.sampled import sampled_response as sampled_response
from .sim.diagram import connection_table as connection_table
from .sim.diagram import draw_block_diagram as draw_block_diagram
from .blocks.shl import SHLFeatures as SHLFeatures
from .blocks.shl import shl as shl

try:
    __version__ = _metadata.version("mrac_control")
except _metadata.PackageNotFoundError:  # running from a source tree
    __version__ = "0+unknown"

__all__ = [
    "adaptive_law", "gain_labels", "gain_layout", "gain_trajectories", "pack_gains",
    "unpack_gains", "lyapunov_function", "create_mrac_iosystem",
    "initial_state", "lyapunov_matrix", "reference_model",
    "IdealGains", "MatchedModel", "MatchingWarning", "check_matching",
    "ideal_gains", "matched_reference_model", "ReferenceModelReport",
    "reference_model_report",
    "DivergenceError", "MemoryBudgetError",
    "Modification", "dead_zone",
    "e_modification", "projection", "sigma_modification",
    "DISCRETIZATIONS", "discretize_law", "sampled_response",
    "Features", "rbf", "external_features", "custom_features",
    "indirect_adaptive_law", "mit_rule_law", "ConcurrentLearning",
    "HistoryStack", "concurrent_learning", "l1_adaptive_law", "shl",
    "SHLFeatures", "simulate", "Guards", "ENGINES", "SimulationResponse",
    "draw_block_diagram", "connection_table",
]
