"""Generated code and the compiled integrator (layer 3).

Beside `mrac_control.sim`: the code generator that fuses a loop's
kernels into one right-hand side, the integrator's template (scipy's
RK45 or DOP853 pair) compiled with it, the engines that run the generated code (numba or Python) and
the checkpointed runner of chunks. Generic in the loop; the robot's
batches and sweeps on top of it live in `mrac_control.twr.batch` and
`mrac_control.twr.sweeps`.
"""

__all__ = []
