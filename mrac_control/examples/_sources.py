"""Reference signals as kernel blocks (sums of sines, square waves, steps).

Generated inside the loop, an exogenous signal reaches the solver as an
exact function of time; as kernels (`mrac_control.kernel`) these blocks
are compiled by the fast paths like the laws.
"""

import math

import numpy as np

from ..kernel.jit import jitable
from .._validation import as_matrix, as_positive_scalar, as_vector
from ..kernel.kernel import Kernel, kernel_system

__all__ = ["sine_source", "step_source"]


@jitable
def _sines_output(t, x, u, theta, y):
    p, terms, square = int(theta[0]), int(theta[1]), theta[2]
    at = 3
    for k in range(p):
        acc = 0.0
        for j in range(terms):
            i = at + 3 * (k * terms + j)
            value = math.sin(theta[i + 1] * t + theta[i + 2])
            if square != 0.0:
                value = 1.0 if value > 0.0 else (-1.0 if value < 0.0 else 0.0)
            acc += theta[i] * value
        y[k] = acc


@jitable
def _steps_output(t, x, u, theta, y):
    period, count = theta[0], int(theta[1])
    k = int(math.floor(t / period)) % count
    y[0] = theta[2 + k]


def sine_source(amplitudes, frequencies, phases=None, *, square=False,
                outputs=("r[0]",), name="source"):
    """Return a block with outputs r_k(t) = sum_j a_kj f(w_kj t + phi_kj).

    f is sin, or sign(sin) (a square wave) with ``square=True``.
    `amplitudes`, `frequencies` and `phases` are (p, terms) arrays, one
    row per output (a 1D array: one output).
    """
    amp = as_matrix(np.atleast_2d(amplitudes), "amplitudes")
    freq = as_matrix(np.atleast_2d(frequencies), "frequencies", amp.shape)
    phase = (np.zeros(amp.shape) if phases is None
             else as_matrix(np.atleast_2d(phases), "phases", amp.shape))
    outputs = list(outputs)
    if len(outputs) != amp.shape[0]:
        raise ValueError(f"outputs: expected {amp.shape[0]} names, got "
                         f"{len(outputs)}")
    table = np.stack([amp, freq, phase], axis=-1).ravel()
    theta = np.concatenate([[amp.shape[0], amp.shape[1], float(square)],
                            table])
    return kernel_system(Kernel(None, _sines_output,
                                lambda params, horizon: theta),
                         inputs=[], outputs=outputs, name=name)


def step_source(period, levels, *, output="r[0]", name="source"):
    """Return a block whose output steps through `levels` every `period` s.

    r(t) = levels[floor(t / period) mod len(levels)].
    """
    period = as_positive_scalar(period, "period")
    levels = as_vector(levels, "levels")
    theta = np.concatenate([[period, levels.size], levels])
    return kernel_system(Kernel(None, _steps_output,
                                lambda params, horizon: theta),
                         inputs=[], outputs=[output], name=name)
