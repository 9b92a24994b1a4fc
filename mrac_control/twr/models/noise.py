"""Seeded measurement noise as a deterministic function of time."""

import math
import numbers

import numpy as np

from ...kernel.jit import jitable
from ..._memory import as_memory_limit, check_noise_grid, noise_grid_bytes
from ..._validation import as_positive_scalar, as_vector

__all__ = ["NoiseSignal", "INTERPOLATIONS", "noise_value", "grid_index",
           "as_seed"]

#: How the noise samples are joined between grid points.
INTERPOLATIONS = ("hold", "linear", "cubic")

_CHUNK = 1024  # samples generated (and cached) at a time


@jitable
def grid_index(t, spacing):
    """Return k with ``k h <= t < (k + 1) h`` on the knots ``k h``.

    Here h is the grid `spacing`. ``floor(t / h)`` can be one off from
    the knots (1.0 / 0.1 = 10, but 1.0 // 0.1 = 9): it is corrected
    against them, so that every evaluation of a grid time picks the
    interval that starts there.
    """
    k = int(math.floor(t / spacing))
    if spacing * k > t:
        k -= 1
    elif spacing * (k + 1) <= t:
        k += 1
    return k


@jitable
def noise_value(t, samples, start, spacing, mode):
    """Return the noise n(t) of one channel from its samples.

    Parameters
    ----------
    t : float
        Time >= 0.
    samples : ndarray
        The channel's samples n_0, n_1, ... (at least up to the index of
        t plus 2).
    start : int
        Offset of n_0 in `samples`.
    spacing : float
        Grid spacing.
    mode : int
        0 hold, 1 linear, 2 cubic (the order of `INTERPOLATIONS`).
    """
    k = grid_index(t, spacing)
    y0 = samples[start + k]
    if mode == 0:
        return y0
    y1 = samples[start + k + 1]
    s = t - spacing * k
    if mode == 1:
        return (y1 - y0) / spacing * s + y0
    # Catmull-Rom slopes, one-sided at t = 0 (n_{-1} = 2 n_0 - n_1).
    before = samples[start + k - 1] if k > 0 else 2.0 * y0 - y1
    m0 = (y1 - before) / (2.0 * spacing)
    m1 = (samples[start + k + 2] - y0) / (2.0 * spacing)
    slope = (y1 - y0) / spacing
    c2 = (3.0 * slope - 2.0 * m0 - m1) / spacing
    c3 = (m0 + m1 - 2.0 * slope) / (spacing * spacing)
    return ((c3 * s + c2) * s + m0) * s + y0


def as_seed(seed, name):
    """Return `seed` as a non-negative int; raise TypeError naming it."""
    if (isinstance(seed, bool) or not isinstance(seed, numbers.Integral)
            or seed < 0):
        raise TypeError(f"{name}: expected a non-negative integer, got "
                        f"{seed!r}")
    return int(seed)


class NoiseSignal:
    """Gaussian noise on a fixed time grid, reproducible for a seed.

    The samples :math:`n_k \\sim N(0, \\mathrm{diag}(\\sigma)^2)`, i.i.d.,
    sit on the grid :math:`t_k = k\\, \\Delta t`, k = 0, 1, ...;
    between grid points they are joined by an interpolant, so that the
    signal is a deterministic function n(t) that an adaptive ODE solver
    may evaluate at any time, in any order, any number of times:

    .. math::

        n(t) = \\sum_k n_k\\, \\phi_k(t), \\qquad n(t_k) = n_k

    - ``'hold'``: zero-order hold, :math:`n(t) = n_k` on
      :math:`[t_k, t_{k+1})` -- a sampled sensor; the jumps force the
      solver to shorten its steps at every grid point.
    - ``'linear'``: linear interpolation (continuous, with kinks).
    - ``'cubic'`` (default): the Catmull-Rom cubic Hermite interpolant
      (slopes :math:`(n_{k+1} - n_{k-1}) / 2\\Delta t`, one-sided at
      t = 0), continuously differentiable, so that the solver's error
      control is not upset at the grid points. Between grid points its
      variance is a little below :math:`\\sigma^2`; at the grid points it
      is exactly the sample.

    The samples are drawn in chunks of 1024 from
    ``numpy.random.default_rng([seed, chunk])``: the signal does not
    depend on the horizon (a short and a long simulation with the same
    seed see the same noise where they overlap) and the chunks are
    statistically independent streams.

    Parameters
    ----------
    std : float or array_like
        Standard deviation of each channel (>= 0); its length sets the
        number of channels (a scalar: one channel).
    spacing : float
        Grid spacing (s), > 0.
    seed : int, optional
        Non-negative seed. Default 0.
    interpolation : {'cubic', 'linear', 'hold'}, optional
        See above. Default ``'cubic'``.
    memory_limit : float, optional
        Bytes the grid of samples may take (8 per sample and channel);
        `table` refuses a horizon that needs more, with a
        `mrac_control.MemoryBudgetError` naming ``spacing``. Default None: a
        quarter of the machine's physical memory.

    Examples
    --------
    >>> noise = NoiseSignal([0.01, 0.01, 0.005], spacing=0.1, seed=3)
    >>> noise(0.25).shape, noise(np.linspace(0, 1, 11)).shape
    ((3,), (3, 11))
    """

    def __init__(self, std, spacing, seed=0, interpolation="cubic", *,
                 memory_limit=None):
        self.std = as_vector(std, "std")
        if np.any(self.std < 0):
            raise ValueError(f"std: must be >= 0, got {self.std.tolist()}")
        self.spacing = as_positive_scalar(spacing, "spacing")
        self.seed = as_seed(seed, "seed")
        if interpolation not in INTERPOLATIONS:
            raise ValueError(f"interpolation: expected one of "
                             f"{INTERPOLATIONS}, got {interpolation!r}")
        self.interpolation = interpolation
        self.mode = INTERPOLATIONS.index(interpolation)
        self.memory_limit = as_memory_limit(memory_limit)
        self._samples = {}
        self._table = np.zeros((self.size, 0))
        self._last = (None, None)

    @property
    def size(self):
        """Number of channels."""
        return self.std.size

    def __repr__(self):
        return (f"NoiseSignal(std={self.std.tolist()}, spacing={self.spacing}, "
                f"seed={self.seed}, interpolation={self.interpolation!r})")

    def samples(self, k):
        """Return the samples n_k at grid indices `k`, (size, len(k)).

        Parameters
        ----------
        k : int or array_like of int
            Grid indices, >= 0 (sample k is the noise at t = k spacing).

        Returns
        -------
        ndarray, (size, len(k))
            The samples, the same for the same seed and index.
        """
        k = np.atleast_1d(np.asarray(k))
        if (k.ndim != 1 or not np.issubdtype(k.dtype, np.integer)
                or np.any(k < 0)):
            raise ValueError("k: expected non-negative integer grid indices")
        out = np.empty((self.size, k.size))
        for chunk in np.unique(k // _CHUNK):
            sel = (k // _CHUNK) == chunk
            out[:, sel] = self._chunk_samples(int(chunk))[:, k[sel] % _CHUNK]
        return out

    def table(self, horizon):
        """Return the samples that cover [0, horizon], (size, count).

        Enough samples for `noise_value` at every t <= horizon (the cubic
        interpolant reads two samples past the interval).

        Parameters
        ----------
        horizon : float
            End of the interval (s).

        Returns
        -------
        ndarray, (size, count)
            Samples 0 to count - 1.

        Raises
        ------
        MemoryBudgetError
            A `ValueError` naming ``spacing``, if the samples would take more
            than `memory_limit`.
        """
        count = check_noise_grid(float(horizon), self.spacing, self.size,
                                 self.memory_limit, "spacing")
        have = self._table.shape[1]
        if have < count:
            # grow geometrically when the doubled grid fits
            double = 2 * have
            size = (double if double > count and noise_grid_bytes(
                double, self.size) <= self.memory_limit else count)
            self._table = self._grown(size)
        return self._table[:, :count]

    def _grown(self, size):
        """The table extended to `size` samples, chunk by chunk."""
        old = self._table
        table = np.empty((self.size, size))
        table[:, :old.shape[1]] = old
        for chunk in range(old.shape[1] // _CHUNK,
                           (size + _CHUNK - 1) // _CHUNK):
            start = chunk * _CHUNK
            stop = min(start + _CHUNK, size)
            # drawn, not cached: the table holds them
            table[:, start:stop] = self._draw(chunk)[:, :stop - start]
        return table

    def __call__(self, t):
        """Return n(t): shape (size,) for a scalar t, (size, len(t)) else.

        A scalar call returns a read-only array (the last value is cached:
        a solver evaluates the loop several times at the same t).
        """
        if np.ndim(t) == 0:
            t = float(t)
            if t != self._last[0]:
                value = self._evaluate(np.array([t]))[:, 0]
                value.flags.writeable = False  # shared by the cache
                self._last = (t, value)
            return self._last[1]
        t = np.asarray(t, dtype=float)
        if t.ndim != 1:
            raise ValueError(f"t: expected a scalar or a 1D array, got "
                             f"{t.ndim} dimensions")
        return self._evaluate(t)

    def _evaluate(self, t):
        if not np.all(np.isfinite(t)) or np.any(t < 0):
            raise ValueError("t: noise is defined for finite t >= 0 only")
        out = np.empty((self.size, t.size))
        if t.size == 0:
            return out
        table = self.table(t.max())
        for c in range(self.size):
            row = table[c]
            for i, ti in enumerate(t):
                out[c, i] = noise_value(ti, row, 0, self.spacing, self.mode)
        return out

    def _draw(self, chunk):
        rng = np.random.default_rng([self.seed, chunk])
        return self.std[:, None] * rng.standard_normal((self.size, _CHUNK))

    def _chunk_samples(self, chunk):
        if chunk not in self._samples:
            self._samples[chunk] = self._draw(chunk)
        return self._samples[chunk]
