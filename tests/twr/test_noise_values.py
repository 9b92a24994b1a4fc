"""Noise interpolation on samples of known polynomials (dt not 1)."""

import numpy as np
import pytest

from mrac_control.twr.models.noise import grid_index, noise_value

DT = 0.25
T = np.arange(12) * DT


@pytest.mark.parametrize("mode", [1, 2])
def test_linear_samples_are_reproduced(mode):
    # linear and cubic (Catmull-Rom) interpolation are exact on a line,
    # including the one-sided first interval
    samples = np.concatenate([[99.0], 3.0 - 2.0 * T])     # start = 1
    for t in (0.0, 0.1, 0.3, 1.1, 2.2):
        assert noise_value(t, samples, 1, DT, mode) == pytest.approx(3.0 - 2.0 * t)


def test_cubic_is_exact_on_a_parabola_inside_and_hold_holds():
    samples = T ** 2
    for t in (0.3, 0.6, 1.35, 2.2):                       # k >= 1
        assert noise_value(t, samples, 0, DT, 2) == pytest.approx(t * t)
    assert noise_value(0.3, samples, 0, DT, 0) == samples[1]
    assert noise_value(0.25, samples, 0, DT, 0) == samples[1]   # on a knot


def test_grid_index_on_and_between_the_knots():
    assert grid_index(1.0, 0.1) == 10          # floor(1.0 / 0.1) = 9
    assert grid_index(0.1 * 3, 0.1) == 3       # the knot itself
    assert grid_index(0.3, 0.1) == 2           # below the knot 0.30000000000000004
    assert grid_index(0.35, 0.1) == 3
    assert grid_index(0.0, 0.1) == 0


def test_sample_indices_must_be_non_negative_integers():
    from mrac_control.twr.models.noise import NoiseSignal
    noise = NoiseSignal(1.0, spacing=0.1, seed=3)
    assert noise.samples(np.array([0, 5])).shape == (1, 2)
    for bad in (np.array([-1]), np.array([0.5]), np.array([[1, 2]])):
        with pytest.raises(ValueError, match="^k: expected non-negative"):
            noise.samples(bad)
