"""A loop's inputs between the output times, as python-control has them."""

import numpy as np

from ..kernel.jit import jitable

__all__ = ["inputs_at"]


@jitable
def inputs_at(t, times, table, uin):
    """Write the inputs at t into `uin`, linear between the columns.

    The interpolation of `control.input_output_response` (clipped at the
    ends): both fast engines call this one function.
    """
    n = times.size
    idx = np.searchsorted(times, t)
    if idx < 1:
        idx = 1
    if idx > n - 1:
        idx = n - 1
    w = (t - times[idx - 1]) / (times[idx] - times[idx - 1])
    for k in range(table.shape[0]):
        uin[k] = table[k, idx - 1] * (1.0 - w) + table[k, idx] * w
