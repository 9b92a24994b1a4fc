"""Seeded measurement noise: reproducible, the requested statistics."""

import numpy as np
import pytest

from mrac_control.twr import NoiseSignal
from mrac_control.twr.models.noise import grid_index, noise_value


def test_same_seed_same_noise_any_evaluation_order():
    a = NoiseSignal([0.1, 0.2, 0.05], spacing=0.1, seed=5)
    b = NoiseSignal([0.1, 0.2, 0.05], spacing=0.1, seed=5)
    t = np.random.default_rng(0).uniform(0.0, 300.0, 500)
    forward = a(np.sort(t))
    backward = np.array([b(s) for s in np.sort(t)[::-1]]).T[:, ::-1]
    np.testing.assert_allclose(forward, backward, rtol=0, atol=1e-15)
    assert not np.allclose(NoiseSignal([0.1, 0.2, 0.05], 0.1, seed=6)(t),
                           a(t))


@pytest.mark.parametrize("interpolation", ["hold", "linear", "cubic"])
def test_scalar_calls_give_the_sample_at_every_grid_time(interpolation):
    # The solver calls n(t) one time at a time. At t = k dt it must see
    # n_k, as the array call does -- also where t // dt rounds down
    # (1.0 // 0.1 = 9) and at chunk boundaries (k = 1024, 2048).
    noise = NoiseSignal(1.0, spacing=0.1, seed=8, interpolation=interpolation)
    k = np.arange(2100)
    t = 0.1 * k
    want = noise.samples(k)[0]
    scalar = np.array([noise(s)[0] for s in t])
    np.testing.assert_allclose(scalar, want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(noise(t)[0], want, rtol=0, atol=1e-12)
    if interpolation == "hold":   # a held sample is returned as it is
        np.testing.assert_array_equal(scalar, want)


def test_noise_does_not_depend_on_the_horizon():
    # The value at a time is fixed by the seed alone: evaluating far
    # ahead first (a long simulation) does not change the early values.
    early = NoiseSignal(1.0, spacing=0.1, seed=2)(np.linspace(0, 5, 51))
    late_first = NoiseSignal(1.0, spacing=0.1, seed=2)
    late_first(5000.0)
    np.testing.assert_array_equal(late_first(np.linspace(0, 5, 51)), early)


@pytest.mark.parametrize("interpolation", ["hold", "linear", "cubic"])
def test_grid_values_have_the_requested_statistics(interpolation):
    # 40 000 i.i.d. N(0, s^2) samples per channel: the sample standard
    # deviation has standard error s / sqrt(2 n) = 0.35 % and the sample
    # mean s / sqrt(n) = 0.5 % of s. Tolerances of 4 standard errors
    # (1.4 %, 2 %) fail a correct generator with probability < 1e-4.
    std = np.array([0.02, 0.5, 3.0])
    noise = NoiseSignal(std, spacing=0.05, seed=1, interpolation=interpolation)
    n = 40_000
    values = noise(0.05 * np.arange(n))  # grid times: the samples
    np.testing.assert_allclose(values, noise.samples(np.arange(n)), atol=1e-12)
    np.testing.assert_allclose(values.std(axis=1), std, rtol=0.014)
    assert np.all(np.abs(values.mean(axis=1)) < 4 * std / np.sqrt(n))
    # channels and neighbouring samples are uncorrelated (|rho| < 4/sqrt(n))
    z = values / std[:, None]
    assert abs(np.corrcoef(z)[0, 1]) < 4 / np.sqrt(n)
    lag1 = np.mean(z[:, 1:] * z[:, :-1], axis=1)
    assert np.all(np.abs(lag1) < 4 / np.sqrt(n))


def test_interpolation_between_grid_points():
    dt = 0.2
    kinds = {k: NoiseSignal(1.0, dt, seed=4, interpolation=k)
             for k in ("hold", "linear", "cubic")}
    s = kinds["hold"].samples(np.arange(12))[0]
    t = dt * (np.arange(10) + 0.5)  # midpoints
    # hold: the left sample; linear: the mean of the neighbours;
    # Catmull-Rom at s = 1/2: (-p0 + 9 p1 + 9 p2 - p3) / 16 (p0 = p1 at 0
    # is replaced by the mirror 2 p1 - p2, giving the one-sided slope).
    np.testing.assert_allclose(kinds["hold"](t)[0], s[:10], atol=1e-14)
    np.testing.assert_allclose(kinds["linear"](t)[0],
                               (s[:10] + s[1:11]) / 2, atol=1e-14)
    p0 = np.concatenate([[2 * s[0] - s[1]], s[:9]])
    expected = (-p0 + 9 * s[:10] + 9 * s[1:11] - s[2:12]) / 16
    np.testing.assert_allclose(kinds["cubic"](t)[0], expected, atol=1e-14)


def test_cubic_noise_is_continuously_differentiable():
    # one-sided difference quotients at grid points (including a chunk
    # boundary at 1024 dt) agree: no kink for the solver to trip over.
    dt, h = 0.1, 1e-6
    noise = NoiseSignal([1.0, 2.0], dt, seed=9)
    knots = dt * np.array([3, 17, 1023, 1024, 1025])
    left = (noise(knots) - noise(knots - h)) / h
    right = (noise(knots + h) - noise(knots)) / h
    np.testing.assert_allclose(left, right, atol=1e-4 * np.abs(left).max())
    # the linear one has kinks there
    lin = NoiseSignal([1.0, 2.0], dt, seed=9, interpolation="linear")
    jump = ((lin(knots + h) - lin(knots)) - (lin(knots) - lin(knots - h))) / h
    assert np.abs(jump).max() > 1.0


def test_zero_std_channel_is_silent():
    noise = NoiseSignal([0.0, 1.0], spacing=0.1, seed=0)
    assert np.all(noise(np.linspace(0, 50, 300))[0] == 0.0)


def test_scalar_value_is_read_only():
    value = NoiseSignal(1.0, spacing=0.1)(0.37)
    with pytest.raises(ValueError):
        value[0] = 1.0


@pytest.mark.parametrize("kwargs, error, name", [
    ({"std": -1.0, "spacing": 0.1}, ValueError, "std"),
    ({"std": [0.1, np.nan], "spacing": 0.1}, ValueError, "std"),
    ({"std": 0.1, "spacing": 0.0}, ValueError, "spacing"),
    ({"std": 0.1, "spacing": -0.1}, ValueError, "spacing"),
    ({"std": 0.1, "spacing": 0.1, "seed": -3}, TypeError, "seed"),
    ({"std": 0.1, "spacing": 0.1, "seed": 2.0}, TypeError, "seed"),
    ({"std": 0.1, "spacing": 0.1, "interpolation": "nearest"}, ValueError,
     "interpolation"),
])
def test_bad_arguments(kwargs, error, name):
    with pytest.raises(error, match=f"^{name}"):
        NoiseSignal(**kwargs)


def test_negative_or_nan_time_is_rejected():
    noise = NoiseSignal(1.0, spacing=0.1)
    with pytest.raises(ValueError, match="^t"):
        noise(-0.5)
    with pytest.raises(ValueError, match="^t"):
        noise(np.array([0.0, np.nan]))


# ----------------------------------------------------------------------
# Noise interpolation on samples of known polynomials (dt not 1).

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
