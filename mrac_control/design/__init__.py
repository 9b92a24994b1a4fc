"""Design tools of the MRAC blocks (layer 2).

The matching condition and its ideal gains, matched reference models,
the Lyapunov function along a response, the report of a reference model
and the LQR gain used by the designs: computations on the blocks'
matrices that sit beside `mrac_control.blocks` and run no simulation.
The public names are re-exported by `mrac_control`.
"""

__all__ = []
