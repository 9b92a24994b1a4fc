"""The views compiled code takes without reference counts are numpy's views.

`borrowed`, `window` and `rows` are plain numpy in Python; compiled, they
build the array headers themselves. Both must address the same numbers
as ``array[a:a + n]`` and ``reshape``: reads see the parent's entries,
writes land in the parent, on contiguous and strided vectors.
"""

import numpy as np
import pytest

from mrac_control.kernel.jit import njit
from mrac_control.kernel.layout import matrix, vector
from mrac_control.kernel.views import borrowed, rows, window

numba = pytest.importorskip("numba")


def _probe(a, start, length, nrows, ncols, out):
    """Read and write through every kind of view; return a sum."""
    b = borrowed(a)
    w = window(b, start, length)
    m = rows(window(b, start, nrows * ncols), nrows, ncols)
    total = 0.0
    for i in range(w.size):
        total += (i + 1) * w[i]
    for i in range(m.shape[0]):
        for j in range(m.shape[1]):
            total += 100.0 * (i + 2 * j) * m[i, j]
    w[0] = -1.0                         # writes the parent
    m[nrows - 1, ncols - 1] += 0.5
    out[0] = w.size
    out[1] = m.shape[0] * 10 + m.shape[1]
    return total


_compiled_probe = njit(_probe)


@pytest.mark.parametrize("step", [1, 2])
def test_compiled_views_address_what_numpy_addresses(step):
    base = np.arange(1.0, 41.0)
    expected_array = base[::step].copy()
    got_array = base.copy()[::step]
    out_py, out_nb = np.zeros(2), np.zeros(2)
    want = _probe(expected_array, 3, 5, 2, 3, out_py)
    got = _compiled_probe(got_array, 3, 5, 2, 3, out_nb)
    # by hand: the window holds a[3:8], the matrix a[3:9] row-major
    a = base[::step]
    by_hand = sum((i + 1) * a[3 + i] for i in range(5)) + sum(
        100.0 * (i + 2 * j) * a[3 + 3 * i + j] for i in range(2)
        for j in range(3))
    assert want == pytest.approx(by_hand, rel=1e-15)
    assert got == pytest.approx(by_hand, rel=1e-15)
    np.testing.assert_array_equal(got_array, expected_array)
    assert got_array[3] == -1.0 and got_array[8] == a[8] + 0.5
    np.testing.assert_array_equal(out_nb, [5, 23])
    np.testing.assert_array_equal(out_py, out_nb)


@njit
def _layout_views(theta):
    v = vector(theta, 0, 3)
    m = matrix(theta, 1, 2, 2)
    return v[0] + 10.0 * v[2] + 100.0 * m[1, 0] + 1000.0 * m[0, 1]


def test_layout_views_read_the_declared_slices():
    # slot 0 says the vector starts at 2, slot 1 the matrix at 5
    theta = np.array([2.0, 5.0, 7.0, 8.0, 9.0, 1.0, 2.0, 3.0, 4.0])
    want = 7.0 + 10.0 * 9.0 + 100.0 * 3.0 + 1000.0 * 2.0
    assert _layout_views.py_func(theta) == want
    assert _layout_views(theta) == want


@njit
def _keeps_counting(n):
    a = np.arange(float(n))
    m = rows(a, 2, n // 2)          # a counted view outlives nothing here
    a = np.zeros(1)                 # drop the first array's own name
    return m[1, 0]


def test_a_counted_matrix_view_keeps_its_array_alive():
    assert _keeps_counting(8) == 4.0
