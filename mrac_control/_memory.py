"""Memory budgets: estimate an allocation and refuse it before it is made.

A batch of runs, a sweep and a noise grid estimate the memory they will
allocate from the sizes that determine it (runs, signals, time points,
noise samples; 8 bytes a float) *before* allocating, and raise
`MemoryBudgetError` when the estimate is above a limit: the keyword
``memory_limit`` (bytes) of `twr.batch.simulate_batch`, `twr.sweeps.sweep`,
`twr.sweeps.monte_carlo` and `twr.NoiseSignal`, by default
`DEFAULT_FRACTION` of the machine's physical memory.
"""

import math
import os

from ._validation import as_positive_scalar

__all__ = ["MemoryBudgetError", "FLOAT_BYTES", "DEFAULT_FRACTION",
           "FALLBACK_MEMORY", "SWEEP_ROW_BYTES", "physical_memory",
           "default_memory_limit", "as_memory_limit", "format_bytes",
           "check_memory", "batch_bytes", "noise_points", "noise_grid_bytes",
           "check_noise_grid", "sweep_bytes"]

#: Bytes of one float64.
FLOAT_BYTES = 8
#: Fraction of the physical memory a computation may use by default.
DEFAULT_FRACTION = 0.25
#: Physical memory assumed where ``os.sysconf`` cannot tell (8 GiB).
FALLBACK_MEMORY = 8 * 2 ** 30
#: Bytes a sweep keeps per run outside its chunks: the parameter row,
#: the scenario, the result row and the DataFrame's row (Python objects;
#: measured with tracemalloc at 2.9 kB per run of `twr.sweeps.monte_carlo`,
#: rounded up).
SWEEP_ROW_BYTES = 4096


class MemoryBudgetError(ValueError, MemoryError):
    """A computation would need more memory than its limit.

    A `ValueError` (a bad argument: the message starts with its name)
    and a `MemoryError`.

    Parameters
    ----------
    message : str
        Names the argument that makes it too big, the estimate and the
        limit.
    estimate, limit : float, optional
        Estimated need and limit, in bytes.
    """

    def __init__(self, message, estimate=None, limit=None):
        super().__init__(message)
        self.estimate, self.limit = estimate, limit


def physical_memory():
    """Return the machine's physical memory in bytes, or None."""
    try:
        pages = os.sysconf("SC_PHYS_PAGES")
        size = os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None
    return pages * size if pages > 0 and size > 0 else None


def default_memory_limit():
    """`DEFAULT_FRACTION` of the physical memory (or `FALLBACK_MEMORY`)."""
    total = physical_memory()
    return DEFAULT_FRACTION * (FALLBACK_MEMORY if total is None else total)


def as_memory_limit(value, name="memory_limit"):
    """Return a limit in bytes: `value` (> 0), or the default for None."""
    if value is None:
        return default_memory_limit()
    return as_positive_scalar(value, name)


def format_bytes(count):
    """Return a byte count as text with a decimal unit, e.g. '2.4 GB'."""
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if count >= size:
            return f"{count / size:.3g} {unit}"
    return f"{count:.0f} B"


def check_memory(estimate, memory_limit, name, what, advice):
    """Raise `MemoryBudgetError` if `estimate` bytes exceed the limit.

    Parameters
    ----------
    estimate : float
        Bytes the computation would allocate.
    memory_limit : float or None
        The limit in bytes (None: `default_memory_limit`).
    name : str
        The argument that makes it big (the message starts with it).
    what : str
        What needs the memory, e.g. ``'1000 runs x 3001 time points'``.
    advice : str
        How to make it fit.
    """
    limit = as_memory_limit(memory_limit)
    if estimate > limit:
        raise MemoryBudgetError(
            f"{name}: {what} need about {format_bytes(estimate)}, over the "
            f"memory limit of {format_bytes(limit)} (memory_limit = "
            f"{limit:.4g} bytes); {advice}", estimate, limit)


def batch_bytes(runs, states, outputs, inputs, params, points):
    """Bytes of a batch of runs of one loop structure.

    Each run holds its states, outputs and inputs at every time point
    and its parameter vector (seeded noise samples included); the inputs
    and parameters are built run by run, then stacked, so they count
    twice:

    .. math::

        8\\, N \\big((n_z + n_y + 2 n_u)\\, n_t + 2 n_\\theta\\big)
    """
    return FLOAT_BYTES * runs * ((states + outputs + 2 * inputs) * points
                                 + 2 * params)


def noise_points(horizon, spacing):
    """Samples per channel of a noise grid of spacing `dt` on [0, horizon].

    ``floor(horizon / spacing) + 4``: the cubic interpolant reads two samples
    past the interval.
    """
    return math.floor(horizon / spacing) + 4


def noise_grid_bytes(points, channels):
    """Bytes of a noise grid: 8 x `channels` x `points`."""
    return FLOAT_BYTES * channels * points


def check_noise_grid(horizon, spacing, channels, memory_limit, name, copies=1):
    """Refuse a noise grid on [0, horizon] above the memory limit.

    Parameters
    ----------
    horizon, spacing : float
        Interval the grid covers and its spacing (s).
    channels : int
        Noise channels.
    memory_limit : float or None
        The limit in bytes (None: `default_memory_limit`).
    name : str
        The name of `dt` for the user (``'noise_spacing'``,
        ``'spacing'``).
    copies : int, optional
        Grids of this size held at once (default 1).

    Returns
    -------
    int
        The samples per channel, `noise_points`.
    """
    points = noise_points(horizon, spacing)
    copies_text = f" x {copies} copies" if copies > 1 else ""
    check_memory(copies * noise_grid_bytes(points, channels), memory_limit,
                 name, f"{spacing:g} s over {horizon:g} s ({points:,} "
                 f"samples x "
                 f"{channels} channels{copies_text})",
                 f"raise {name} (a sensor's sample time is rarely below "
                 f"1 ms) or shorten the horizon")
    return points


def sweep_bytes(runs, chunk_runs, run_bytes, workers=1):
    """Bytes of a sweep run in chunks.

    Every run keeps `SWEEP_ROW_BYTES` (its rows); each of `workers`
    chunks in progress holds `chunk_runs` runs of `run_bytes` each:

    .. math::

        N\\, b_\\mathrm{row} + w\\, \\min(N, c)\\, b_\\mathrm{run}
    """
    return (runs * SWEEP_ROW_BYTES
            + workers * min(runs, chunk_runs) * run_bytes)
