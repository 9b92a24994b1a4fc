"""Speed and scale (layer 6): fused and batch simulation, sweeps.

- `fused_loop`, `simulate_fused` -- the tracking loop as one
  `control.nlsys` whose right-hand side evaluates the whole closed loop
  at once (same signal and state names as `twr.build_loop`);
- `simulate_batch` -- many runs at once (numba or Python engine,
  per-run Dormand-Prince 5(4) error control), returning a
  `BatchResponse`;
- `input_output_response` -- python-control's call for any loop of
  kernel blocks (the MRAC family's benchmarks, a user's MRAC loop);
- `uncertainty_study` -- `mrac_control.analysis.uncertainty_study` on
  the batch path;
- `sweep`, `monte_carlo` -- parameter grids and random draws as a
  pandas DataFrame of metrics, optionally on a
  `concurrent.futures.Executor` (process pool, dask).

All of them run the loop `mrac_control.twr.simulate` runs: its
right-hand side is generated from the blocks' own equations
(`mrac_control.kernel`), so a new law or robot option is covered here as
soon as it is a kernel block.
"""

from ..kernel.jit import numba_available as numba_available
from ..twr.batch.simulate import DEFAULT_ATOL as DEFAULT_ATOL
from ..twr.batch.simulate import DEFAULT_RTOL as DEFAULT_RTOL
from ..twr.batch.simulate import ENGINES as ENGINES
from ..twr.batch.simulate import simulate_batch as simulate_batch
from ..twr.batch.response import BatchResponse as BatchResponse
from ..twr.batch.fused import fused_loop as fused_loop
from ..twr.batch.fused import simulate_fused as simulate_fused
from ..engine.response import input_output_response as input_output_response
from ..twr.sweeps.sweep import DEFAULT_CHUNK_SIZE as DEFAULT_CHUNK_SIZE
from ..twr.sweeps.sweep import DEFAULT_RANGES as DEFAULT_RANGES
from ..twr.sweeps.sweep import monte_carlo as monte_carlo
from ..twr.sweeps.sweep import sweep as sweep
from .uncertainty import uncertainty_study as uncertainty_study
from ..twr.sweeps.variants import SWEEP_PARAMETERS as SWEEP_PARAMETERS
from ..twr.sweeps.variants import scenario_variant as scenario_variant

__all__ = [
    "DEFAULT_ATOL", "DEFAULT_RTOL", "ENGINES", "numba_available",
    "simulate_batch", "BatchResponse", "fused_loop", "simulate_fused",
    "input_output_response",
    "DEFAULT_CHUNK_SIZE", "DEFAULT_RANGES", "monte_carlo", "sweep",
    "SWEEP_PARAMETERS", "scenario_variant", "uncertainty_study",
]
