"""Divergence is reported with its time and signal (issue 4, item 5).

The crossing times are checked against closed-form solutions of small
ODEs whose solutions are known by hand.
"""

import warnings

import control as ct
import numpy as np
import pytest

import mrac_control as mc

from mrac_control import twr
from mrac_control.sim.guards import DivergenceError, guarded_response


def exponential(a=0.8, states=("x[0]",)):
    """x' = a x, output y = 2 x: x(t) = x0 exp(a t)."""
    return ct.nlsys(lambda t, x, u, p: a * x, lambda t, x, u, p: 2 * x,
                    inputs=0, states=list(states), outputs=["y"], name="exp")


def test_state_bound_time_matches_closed_form():
    # x(t) = exp(0.8 t) reaches 50 at t = ln(50) / 0.8
    sys = exponential()
    t = np.linspace(0, 10, 101)
    with pytest.raises(DivergenceError) as info:
        guarded_response(sys, t, 0.0, 1.0, bounds={"x[0]": 50.0},
                         solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
    err = info.value
    assert err.signal == "x[0]"
    assert err.time == pytest.approx(np.log(50.0) / 0.8, rel=1e-8)
    assert err.value == pytest.approx(50.0, rel=1e-6)
    assert err.bound == 50.0
    assert "x[0]" in str(err) and f"{err.time:.6g}" in str(err)
    # the partial response stops at the last output time before it
    assert err.response.time[-1] <= err.time
    assert err.response.time[-1] > err.time - 0.1
    assert isinstance(err, RuntimeError)


def _constant_rate(t, x, u, theta, dx):
    dx[0] = 3.0
    dx[1] = 0.0


def _state_output(t, x, u, theta, y):
    y[0] = x[0]
    y[1] = x[1]


def test_gain_bound_watches_the_states_a_block_declares_gains():
    # theta' = 3 (constant): |theta| = 12 at t = (12 - 0.5) / 3; the
    # name says nothing: the block declares which states are gains
    from mrac_control.kernel.kernel import Kernel, kernel_system

    sys = kernel_system(Kernel(_constant_rate, _state_output,
                               lambda params, horizon: np.zeros(0),
                               feedthrough=False),
                        inputs=[], outputs=["y[0]", "y[1]"],
                        states=["theta", "K1[0,0]"], gains=["theta"],
                        name="gain")
    assert mc.gain_layout(sys).tolist() == [True, False]
    t = np.linspace(0, 10, 11)
    response = guarded_response(sys, t, 0.0, [0.5, 100.0], gain_bound=12.0,
                                on_divergence="flag")
    assert response.diverged
    assert response.divergence.signal == "theta"
    assert response.divergence.time == pytest.approx(11.5 / 3, rel=1e-9)
    # 'K1[0,0]' = 100 is not declared a gain: not bounded by gain_bound
    assert response.time[-1] == 3.0


def test_a_block_that_declares_no_gains_refuses_a_gain_bound():
    sys = ct.nlsys(lambda t, x, u, p: np.array([3.0]), None, inputs=0,
                   states=["K1[0,0]"], outputs=1, name="plain")
    assert mc.gain_layout(sys).tolist() == [False]
    with pytest.raises(ValueError, match="^gain_bound: the system has no "
                       "adaptive gains"):
        guarded_response(sys, [0.0, 1.0], 0.0, [0.5], gain_bound=12.0)


def test_output_bound_uses_the_output_function():
    # y = 2 exp(0.8 t) reaches 20 at t = ln(10) / 0.8
    sys = exponential()
    t = np.linspace(0, 10, 101)
    response = guarded_response(sys, t, 0.0, 1.0, bounds={"y": 20.0},
                                on_divergence="flag",
                                solve_ivp_kwargs={"rtol": 1e-10,
                                                  "atol": 1e-12})
    assert response.divergence.signal == "y"
    assert response.divergence.time == pytest.approx(np.log(10) / 0.8,
                                                     rel=1e-8)


def test_finite_escape_is_reported_near_the_escape_time():
    # x' = x^2, x(0) = 1: x = 1 / (1 - t) escapes at t = 1
    sys = ct.nlsys(lambda t, x, u, p: x ** 2, None, inputs=0,
                   states=["x[0]"], outputs=1, name="escape")
    t = np.linspace(0, 2, 21)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        response = guarded_response(sys, t, 0.0, 1.0, on_divergence="flag")
    err = response.divergence
    assert response.diverged and err.signal == "x[0]"
    assert 0.99 < err.time <= 1.0 + 1e-6
    assert response.time[-1] <= 1.0


def test_non_finite_derivative_names_the_signal():
    # z grows like t; w's derivative turns NaN at t = 0.5
    def rhs(t, x, u, p):
        return np.array([1.0, np.nan if t > 0.5 else 0.0])

    sys = ct.nlsys(rhs, None, inputs=0, states=["z", "w"], outputs=2,
                   name="nan")
    with pytest.raises(DivergenceError) as info:
        guarded_response(sys, np.linspace(0, 1, 11), 0.0, 0.0)
    assert info.value.signal == "w"
    assert 0.4 < info.value.time <= 0.5 + 1e-9
    assert "non-finite" in str(info.value)


def test_no_divergence_gives_the_plain_response():
    sys = exponential(a=-1.0)
    t = np.linspace(0, 3, 31)
    kw = {"solve_ivp_kwargs": {"rtol": 1e-8, "atol": 1e-10}}
    guarded = guarded_response(sys, t, 0.0, 2.0, bounds={"x[0]": 5.0}, **kw)
    plain = ct.input_output_response(sys, t, 0.0, 2.0, **kw)
    assert not guarded.diverged and guarded.divergence is None
    np.testing.assert_allclose(guarded.states, plain.states, rtol=1e-12)
    np.testing.assert_allclose(guarded.states[0], 2 * np.exp(-t), rtol=1e-6)


def test_user_events_are_kept():
    sys = exponential()
    calls = []

    def mine(t, x):
        calls.append(t)
        return 1.0

    guarded_response(sys, np.linspace(0, 1, 5), 0.0, 1.0,
                     solve_ivp_kwargs={"events": mine})
    assert calls


def test_twr_simulate_reports_gain_divergence():
    scenario = twr.paper_scenario()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(DivergenceError) as info:
            twr.simulate(scenario, horizon=2.0, guards=mc.Guards(gain_bound=1.05))
        flag = mc.Guards(gain_bound=1.05, on_divergence="flag")
        flagged = twr.simulate(scenario, horizon=2.0, guards=flag)
        linear = twr.simulate_linear(scenario, horizon=2.0, guards=flag)
    err = info.value
    assert err.signal.startswith("mrac_K1[") and err.bound == 1.05
    assert 0 < err.time < 2.0
    K1 = flagged.states[[flagged.state_labels.index(err.signal)]]
    assert np.abs(K1).max() <= 1.05 + 1e-9
    assert flagged.diverged and flagged.divergence.time == pytest.approx(
        err.time)
    assert linear.diverged and linear.divergence.signal.startswith("mrac_K")
    # without a bound the paper scenario runs to the end, unflagged
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ok = twr.simulate(scenario, horizon=0.5)
    assert not ok.diverged and ok.time[-1] == 0.5
