"""Shipped examples built from the package's blocks.

- `mrac_control.examples.rohrs` -- the Rohrs counterexample (Rohrs et
  al. 1985): the unmodified law loses stability under unmodelled
  dynamics; the robust modifications of `mrac_control.blocks.modifications`
  compared.
- `mrac_control.examples.wing_rock` -- wing rock (Chowdhary & Johnson
  2010): a matched nonlinear uncertainty cancelled by W^T phi(x); on a
  step reference, the plain law against concurrent learning.
- `mrac_control.examples.benchmarks` -- satellite spin (MIMO, direct
  MRAC), a mass-spring-damper (indirect MRAC), L1 against MRAC.
- `mrac_control.examples.astrom` -- Astrom & Wittenmark Examples 5.2
  (MIT rule) and 5.7 (Lyapunov rule) as python-control's examples run
  them.
"""

from .rohrs import rohrs_gains as rohrs_gains
from .rohrs import rohrs_law as rohrs_law
from .rohrs import rohrs_loop as rohrs_loop
from .rohrs import rohrs_summary as rohrs_summary
from .rohrs import simulate_rohrs as simulate_rohrs
from .rohrs import stability_interval as stability_interval
from .astrom import astrom_lyapunov as astrom_lyapunov
from .astrom import astrom_mit as astrom_mit
from .benchmarks import l1_benchmark as l1_benchmark
from .benchmarks import mass_spring_damper as mass_spring_damper
from .benchmarks import satellite_spin as satellite_spin
from .wing_rock import wing_rock as wing_rock
from .wing_rock import wing_rock_loop as wing_rock_loop
from .wing_rock import wing_rock_steps as wing_rock_steps

__all__ = [
    "rohrs_gains", "rohrs_law", "rohrs_loop", "rohrs_summary",
    "simulate_rohrs", "stability_interval", "wing_rock", "wing_rock_loop",
    "wing_rock_steps", "satellite_spin", "mass_spring_damper", "l1_benchmark",
    "astrom_mit", "astrom_lyapunov",
]
