"""Simulation of MRAC loops (layer 3).

The closed loop and its guarded simulation (divergence guards and their
`DivergenceError`), sampled loops under a zero-order hold, the
concurrent-learning response, the inputs of a run and the block diagram
of a loop: the services that run the blocks of `mrac_control.blocks`.
The public names are re-exported by `mrac_control`.
"""

__all__ = []
