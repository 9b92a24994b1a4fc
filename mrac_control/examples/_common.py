"""Pieces shared by the benchmark examples: a summary and a time source."""

from dataclasses import dataclass, field
from typing import Optional

import control as ct
import numpy as np

__all__ = ["BenchmarkSummary", "time_source", "window_rms",
           "relative_error"]


@dataclass(frozen=True)
class BenchmarkSummary:
    """The numbers a benchmark run is judged by.

    The parameters are its fields.

    Parameters
    ----------
    name : str
        Benchmark and variant, e.g. ``'wing_rock/features'``.
    rms_error : float
        RMS of the tracking error over `window` (all tracked signals).
    window : (float, float)
        The time window of `rms_error`.
    final : dict
        Final values of the adapted parameters by name (arrays).
    true : dict
        The true (ideal) values of the same parameters, where known.
    relative_error : dict
        ``||final - true|| / ||true||`` per parameter in `true`.
    extra : dict
        Benchmark-specific numbers.
    """

    name: str
    rms_error: float
    window: tuple
    final: dict = field(default_factory=dict)
    true: dict = field(default_factory=dict)
    relative_error: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)


def time_source(func, output="r[0]", name="source"):
    """Return a static block whose output is ``func(t)``.

    Generating an exogenous signal inside the loop gives the solver the
    exact function instead of an interpolated table.
    """
    if not callable(func):
        raise TypeError(f"reference: expected a function of time, got "
                        f"{type(func).__name__}")
    outputs = [output] if isinstance(output, str) else list(output)

    def outfcn(t, x, u, params):
        return np.atleast_1d(np.asarray(func(t), dtype=float))

    return ct.nlsys(None, outfcn, inputs=0, outputs=outputs, name=name)


def window_rms(response, signals, references, window):
    """Return the RMS of ``signals - references`` over a time window.

    The RMS is of the Euclidean error norm, sampled on the response's
    (uniform) time grid.
    """
    t = np.asarray(response.time)
    keep = (t >= window[0]) & (t <= window[1])
    err = np.array([np.asarray(response.outputs[a])[keep]
                    - np.asarray(response.outputs[b])[keep]
                    for a, b in zip(signals, references)])
    return float(np.sqrt(np.mean(np.sum(err ** 2, axis=0))))


def relative_error(value, true: Optional[np.ndarray]):
    """Return ``||value - true|| / ||true||``."""
    value, true = np.asarray(value, dtype=float), np.asarray(true, dtype=float)
    return float(np.linalg.norm(value - true) / np.linalg.norm(true))
