"""Parameter grids and Monte Carlo draws of the tracking loop.

`sweep` runs a grid of scenario variants and `monte_carlo` random draws
(`scenario_variant` makes one variant), on the batch path in chunks,
optionally on a `concurrent.futures.Executor` (process pool, dask) and
checkpointed, and returns a pandas DataFrame of metrics.
"""

from .grid import monte_carlo as monte_carlo
from .grid import sweep as sweep
from .variants import scenario_variant as scenario_variant

__all__ = ["sweep", "monte_carlo", "scenario_variant"]
