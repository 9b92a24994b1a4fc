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
from ..kernel.layout import Layout, array, flag, matrix, real, size, vector

__all__ = ["sine_source", "step_source"]

#: A sum of sines: p outputs of `terms` terms, each (amplitude,
#: frequency, phase), and whether f is sign(sin).
_SINES = Layout("sines", size("p"), size("terms"), flag("square"),
                array("terms_table", "p * terms", 3))
_S = _SINES.slots
_sines_static = _SINES.static
#: A staircase: the period and the levels.
_STEPS = Layout("steps", real("period"), size("count"),
                array("levels", "count"))
_T = _STEPS.slots
_steps_static = _STEPS.static


@jitable
def _sines_output(t, x, u, theta, y):
    p, terms = _sines_static(theta, _S.p), _sines_static(theta, _S.terms)
    square = _sines_static(theta, _S.square)
    table = matrix(theta, _S.terms_table, p * terms, 3)
    for k in range(p):
        acc = 0.0
        for j in range(terms):
            i = k * terms + j
            value = math.sin(table[i, 1] * t + table[i, 2])
            if square:
                value = 1.0 if value > 0.0 else (-1.0 if value < 0.0 else 0.0)
            acc += table[i, 0] * value
        y[k] = acc


@jitable
def _steps_output(t, x, u, theta, y):
    period, count = theta[_T.period], _steps_static(theta, _T.count)
    k = int(math.floor(t / period)) % count
    y[0] = vector(theta, _T.levels, count)[k]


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
    values = dict(p=amp.shape[0], terms=amp.shape[1], square=square,
                  terms_table=np.stack([amp, freq, phase],
                                       axis=-1).reshape(-1, 3))
    return kernel_system(Kernel(None, _sines_output,
                                _SINES.packing(lambda params, horizon: values)),
                         inputs=[], outputs=outputs, name=name)


def step_source(period, levels, *, output="r[0]", name="source"):
    """Return a block whose output steps through `levels` every `period` s.

    r(t) = levels[floor(t / period) mod len(levels)].
    """
    period = as_positive_scalar(period, "period")
    levels = as_vector(levels, "levels")
    values = dict(period=period, levels=levels)
    return kernel_system(Kernel(None, _steps_output,
                                _STEPS.packing(lambda params, horizon: values)),
                         inputs=[], outputs=[output], name=name)
