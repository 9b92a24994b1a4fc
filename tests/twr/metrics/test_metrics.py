"""Tracking metrics against hand computations on analytic errors."""

import control as ct
import numpy as np
import pytest

from mrac_control.twr.metrics.tracking import (METRIC_NAMES,
                                               metrics_from_arrays)
from mrac_control.twr.metrics import settling_time, tracking_metrics
from mrac_control.twr import Scenario, simulate

# d(t) = d0 exp(-a t) along a fixed direction; heading theta0 exp(-b t)
# shifted by 2 pi (so that only wrapping brings it back); u_1 = c exp(-a t),
# u_2 = k; u_a = 1 - 4 exp(-t); r_a = sin(t).
T, N = 10.0, 20001
D0, A_RATE, PHI = 1.5, 0.8, 0.6
TH0, B_RATE = -0.9, 2.0
C, K = 3.0, 0.5


@pytest.fixture
def analytic():
    t = np.linspace(0.0, T, N)
    d = D0 * np.exp(-A_RATE * t)
    return dict(
        time=t, x_e=d * np.cos(PHI), y_e=d * np.sin(PHI),
        psi_e=TH0 * np.exp(-B_RATE * t) + 2 * np.pi,
        u1=C * np.exp(-A_RATE * t), u2=np.full_like(t, K),
        u_a=1.0 - 4.0 * np.exp(-t), r_a=np.sin(t))


def exp_integrals(amp, rate, horizon):
    """Integrals of amp e^(-rate t), amp^2 e^(-2 rate t), t amp e^(-rate t)."""
    e = np.exp(-rate * horizon)
    iae = amp * (1 - e) / rate
    ise = amp ** 2 * (1 - e ** 2) / (2 * rate)
    itae = amp * (1 / rate ** 2 - e * (horizon / rate + 1 / rate ** 2))
    return iae, ise, itae


def test_metrics_of_exponential_decay(analytic):
    m = metrics_from_arrays(**analytic)
    assert tuple(m) == METRIC_NAMES
    iae, ise, itae = exp_integrals(D0, A_RATE, T)
    assert m["iae_position"] == pytest.approx(iae, rel=1e-6)
    assert m["ise_position"] == pytest.approx(ise, rel=1e-6)
    assert m["itae_position"] == pytest.approx(itae, rel=1e-6)
    assert m["rms_position"] == pytest.approx(np.sqrt(ise / T), rel=1e-6)
    assert m["peak_position"] == pytest.approx(D0, rel=1e-12)
    assert m["final_position"] == pytest.approx(D0 * np.exp(-A_RATE * T),
                                                rel=1e-9)
    # wrapped heading: |theta0| exp(-b t)
    iae_h, ise_h, itae_h = exp_integrals(abs(TH0), B_RATE, T)
    assert m["iae_heading"] == pytest.approx(iae_h, rel=1e-6)
    assert m["ise_heading"] == pytest.approx(ise_h, rel=1e-6)
    assert m["itae_heading"] == pytest.approx(itae_h, rel=1e-6)
    effort = C ** 2 * (1 - np.exp(-2 * A_RATE * T)) / (2 * A_RATE) + K ** 2 * T
    assert m["control_effort"] == pytest.approx(effort, rel=1e-6)
    assert m["peak_u_a"] == pytest.approx(3.0, rel=1e-12)   # |1 - 4| at t = 0
    assert m["peak_r_a"] == pytest.approx(1.0, abs=1e-6)    # sin near pi/2


@pytest.mark.parametrize("band", [0.05, 0.2])
def test_settling_time_of_exponential_decay(analytic, band):
    t_star = np.log(D0 / band) / A_RATE     # d(t*) = band
    dt = T / (N - 1)
    ts = metrics_from_arrays(**analytic, band=band)["settling_time"]
    assert t_star < ts <= t_star + dt


def test_never_settles(analytic):
    analytic["x_e"] = np.full(N, 1.0)
    analytic["y_e"] = np.zeros(N)
    m = metrics_from_arrays(**analytic)
    assert m["settling_time"] is None
    assert m["rms_position"] == pytest.approx(1.0)
    assert m["itae_position"] == pytest.approx(T ** 2 / 2)


def test_itae_counts_time_from_the_first_sample(analytic):
    shifted = dict(analytic, time=analytic["time"] + 100.0)
    m0, m1 = metrics_from_arrays(**analytic), metrics_from_arrays(**shifted)
    assert m1["itae_position"] == pytest.approx(m0["itae_position"], rel=1e-9)
    assert m1["settling_time"] == pytest.approx(m0["settling_time"] + 100.0)


def test_tracking_metrics_on_a_simulated_loop():
    # B drives straight on at 1 m/s; A starts 1 m behind on the same line
    # with the same heading; the law u_1 = -a x_e, u_2 = 0 gives exactly
    # x_e = exp(-a t), y_e = psi_e = 0, u_a = 1 + a exp(-a t), r_a = 0.
    a = 2.0
    law = ct.ss(np.zeros((0, 0)), np.zeros((0, 3)), np.zeros((2, 0)),
                [[-a, 0.0, 0.0], [0.0, 0.0, 0.0]],
                inputs=["x_e", "y_e", "psi_e"], outputs=["u[0]", "u[1]"],
                name="p_law")
    scenario = Scenario(name="behind", posture_a=(-1.0, 0.0, 0.0),
                        posture_b=(0.0, 0.0, 0.0), u_b=1.0, r_b=0.0,
                        horizon=3.0, output_spacing=0.001)
    response = simulate(scenario, controller=law, rtol=1e-10, atol=1e-12)
    m = tracking_metrics(response, band=0.1)
    iae, ise, itae = exp_integrals(1.0, a, 3.0)
    assert m["iae_position"] == pytest.approx(iae, rel=1e-5)
    assert m["ise_position"] == pytest.approx(ise, rel=1e-5)
    assert m["itae_position"] == pytest.approx(itae, rel=1e-5)
    assert m["control_effort"] == pytest.approx(a ** 2 * ise, rel=1e-5)
    assert m["peak_u_a"] == pytest.approx(1.0 + a, rel=1e-9)
    assert m["peak_r_a"] == pytest.approx(0.0, abs=1e-12)
    assert m["iae_heading"] == pytest.approx(0.0, abs=1e-12)
    assert np.log(10.0) / a < m["settling_time"] <= np.log(10.0) / a + 0.001


def test_settling_time_still_works():
    t = np.arange(5.0)
    assert settling_time(t, [1.0, 0.5, 0.01, 0.02, 0.0], band=0.05) == 2.0


# --- bad input ---------------------------------------------------------------

@pytest.mark.parametrize("change, pattern", [
    ({"y_e": np.zeros(5)}, r"^y_e: expected 20001 entries, got 5"),
    ({"u2": np.full(N, np.nan)}, r"^u2: has non-finite"),
    ({"time": np.linspace(T, 0.0, N)}, r"^time: must be strictly increasing"),
    ({"time": np.zeros(N)}, r"^time: must be strictly increasing"),
    ({"band": 0.0}, r"^band: must be > 0"),
])
def test_bad_arrays(analytic, change, pattern):
    with pytest.raises(ValueError, match=pattern):
        metrics_from_arrays(**{**analytic, **change})


def test_too_few_samples():
    one = [0.0]
    with pytest.raises(ValueError, match=r"^time: needs at least 2"):
        metrics_from_arrays(one, one, one, one, one, one, one, one)


def test_response_without_the_signals():
    response = ct.TimeResponseData(np.linspace(0, 1, 3), np.zeros((1, 3)),
                                   states=np.zeros((1, 3)),
                                   output_labels=["y"], state_labels=["s"],
                                   issiso=False)
    with pytest.raises(ValueError, match=r"^response: has no output .*'x_e'"):
        tracking_metrics(response)
