"""Astrom & Wittenmark's example: the documented grid, reference, window."""

import numpy as np
import pytest

from mrac_control.examples.astrom import (astrom_mit, astrom_reference,
                                          astrom_time)

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")


def test_grid_reference_and_the_second_half_window():
    t = astrom_time(10.0, 0.5)
    np.testing.assert_array_equal(t, np.arange(0.0, 10.0, 0.5))
    # square wave of period 20 s: +1 for the first 10 s, -1 after
    np.testing.assert_array_equal(astrom_reference([0.0, 9.9, 10.0, 19.9]),
                                  [1.0, 1.0, -1.0, -1.0])
    resp, summary = astrom_mit(horizon=4.0)
    last = resp.time[-1]
    assert summary.window == (pytest.approx(last / 2), pytest.approx(last))
    err = resp.outputs[0] - resp.outputs[1]
    half = resp.time >= last / 2          # the samples of the second half
    assert summary.rms_error == pytest.approx(np.sqrt(np.mean(err[half] ** 2)),
                                              rel=1e-12)
    np.testing.assert_allclose(summary.true["theta"], [4.0, 2.0])
