"""Block equations as plain functions on numbers (layer 1).

The lowest layer of the package above its private utilities: each
block's arithmetic written once as numba-compilable functions on floats
and arrays (`Kernel`, `kernel_system`; the adaptive law's equations in
``law_equations``; optional numba in ``jit``), so that python-control's
blocks and the compiled fast paths call the very same functions. It
imports nothing else of the package.
"""

from .kernel import Kernel as Kernel
from .kernel import kernel_system as kernel_system
from .kernel import kernel_of as kernel_of
from .kernel import with_param_prefix as with_param_prefix
from .kernel import pack_linear as pack_linear
from .kernel import linear_update as linear_update
from .kernel import linear_output as linear_output

__all__ = ["Kernel", "kernel_system", "kernel_of", "with_param_prefix",
           "pack_linear", "linear_update", "linear_output"]
