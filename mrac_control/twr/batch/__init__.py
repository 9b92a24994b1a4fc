"""Many runs of the tracking loop at once, on its generated code.

- `simulate_batch` -- many scenarios (initial postures, gains, robots)
  integrated together, on the package's compiled Dormand-Prince
  integrator (``engine='compiled_dopri'``) or `scipy.integrate.solve_ivp`
  run by run (``'compiled'``, ``'generated'``), each run with its own
  Dormand-Prince 5(4) error control; a `BatchResponse`;
- `fused_loop`, `simulate_fused` -- one run's loop as a single
  `control.nlsys` whose right-hand side is the generated code (same
  signal and state names as `mrac_control.twr.build_loop`).

The right-hand side is generated from the blocks' own equations
(`mrac_control.kernel`), so a new law or robot option runs here as soon
as it is a kernel block. Sweeps build on it (`mrac_control.twr.sweeps`).
"""

from .simulate import simulate_batch as simulate_batch
from .response import BatchResponse as BatchResponse
from .fused import fused_loop as fused_loop
from .fused import simulate_fused as simulate_fused

__all__ = ["simulate_batch", "BatchResponse", "fused_loop", "simulate_fused"]
