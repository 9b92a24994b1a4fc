"""Block equations as plain functions on numbers (layer 1).

The lowest layer of the package above its private utilities: each
block's arithmetic written once as numba-compilable functions on floats
and arrays (`Kernel`, `kernel_system`; the adaptive law's equations in
``law_equations``; the parameter vectors they read declared as named
slices, `Layout`; optional numba in ``jit``; the views compiled code
takes of its arrays without reference counts, ``views``), so that
python-control's blocks and the compiled fast paths call the very same
functions. It imports nothing else of the package.
"""

from .kernel import Kernel as Kernel
from .kernel import kernel_system as kernel_system
from .kernel import kernel_of as kernel_of
from .kernel import with_param_prefix as with_param_prefix
from .layout import Layout as Layout

__all__ = ["Kernel", "kernel_system", "kernel_of", "with_param_prefix",
           "Layout"]
