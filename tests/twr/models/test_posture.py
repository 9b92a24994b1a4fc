"""Heading wrap to (-pi, pi]: the boundary goes to +pi."""

import numpy as np

from mrac_control.twr.models.posture import wrapped


def test_wrap_boundaries():
    np.testing.assert_array_equal(
        wrapped(np.array([-np.pi, np.pi, 3 * np.pi, -3 * np.pi])),
        [np.pi, np.pi, np.pi, np.pi])
    np.testing.assert_allclose(wrapped(np.array([0.5, -0.5, 2 * np.pi + 0.5,
                                                 -2 * np.pi - 0.5])),
                               [0.5, -0.5, 0.5, -0.5], atol=1e-12)
    assert wrapped(-np.pi) == np.pi
