"""The controllers of the tracking loop (layer 2 of the robot application).

Above the robot models (`mrac_control.twr.models`), below the loop and
its simulation. The controller laws (`lqr_law`, `place_law`,
`kanayama_law`, the integral baselines, the robot's adaptive law), the
command chain from the controller output to robot A (command block,
saturation deficit, inner velocity loops) and the registry of
controllers by name (`registry`): each controller module registers its
factories with `register` when imported, and importing this package
imports them all. The public names are re-exported by
`mrac_control.twr`.
"""

from . import mrac as mrac
from . import baselines as baselines
from . import integral as integral
from . import adaptive_variants as adaptive_variants
from . import adaptive_integral as adaptive_integral

#: The controller modules: importing them registered their controllers.
CONTROLLER_MODULES = (mrac, baselines, integral, adaptive_variants,
                      adaptive_integral)

__all__ = []
