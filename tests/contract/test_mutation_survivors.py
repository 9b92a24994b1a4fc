"""Tests for bugs the mutation check planted and the suite missed.

Each test names the mutant of ``tests/mutation/mutate.py`` it kills;
the expected values are computed by hand or by another library.
"""

import numpy as np
import pytest
from scipy.interpolate import interp1d

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.metrics import position_error, true_position_error
from mrac_control.twr.studies.uncertainty import (STEADY_WINDOW,
                                               uncertainty_metrics)
from mrac_control.sim.guards import default_gain_bound
from mrac_control.sim.inputs import inputs_at


def test_error_bound_formula_for_unequal_rates():
    # error-bound-no-sqrt. Am = diag(-1, -4), Q = 2 I: P = diag(1, 1/4),
    # lambda_max(P)/lambda_min(P) = 4, alpha = 2 / 1 = 2, so
    # |e(t)| <= sqrt(4) |e0| exp(-t) and V(t) <= V0 exp(-2 t).
    rep = mc.reference_model_report(np.diag([-1.0, -4.0]), 2.0 * np.eye(2))
    assert rep.condition_number == pytest.approx(4.0, rel=1e-12)
    assert rep.decay_rate == pytest.approx(2.0, rel=1e-12)
    t = np.array([0.0, 0.5, 2.0])
    np.testing.assert_allclose(rep.error_bound(t, 0.5), np.exp(-t),
                               rtol=1e-12)
    np.testing.assert_allclose(rep.V_bound(t, 3.0), 3.0 * np.exp(-2 * t),
                               rtol=1e-12)
    # the slow axis decays as exp(-t): the bound holds with factor 2
    assert np.all(0.5 * np.exp(-t) <= rep.error_bound(t, 0.5))


@pytest.mark.parametrize("gains, bound", [
    (np.zeros((2, 3)), 100.0),            # the floor: 100 x 1
    ([[0.2, -0.1]], 100.0),               # below the floor
    ([[0.5, -3.0]], 300.0),               # 100 x the largest magnitude
    (np.zeros(0), 100.0)])
def test_default_gain_bound_by_hand(gains, bound):
    # gain-bound-floor-dropped
    assert default_gain_bound(gains) == pytest.approx(bound, rel=1e-15)


def test_steady_error_is_the_largest_in_the_last_window():
    # steady-error-mean. Window: the last STEADY_WINDOW = 5 s of 0..10 s,
    # errors 0.1, 0.5, 0.2, 0.2, 0.2, 0.2 there (largest 0.5, mean 0.23).
    assert STEADY_WINDOW == 5.0
    time = np.arange(11.0)
    err = np.array([3.0, 2.0, 1.0, 1.0, 0.5, 0.1, 0.5, 0.2, 0.2, 0.2, 0.2])
    # x_e, y_e as 3-4-5 scalings of the error
    x_e, y_e = 0.6 * err, 0.8 * err
    w_R = np.full(11, 4.0)
    w_L = np.array([5.0, -7.5, *np.zeros(9)])
    out = uncertainty_metrics(time, x_e, y_e, w_R, w_L, t_change=8.0)
    assert out["steady_error"] == pytest.approx(0.5, rel=1e-12)
    # trapezoid over t = 8, 9, 10 of 0.2: 0.4
    assert out["iae_after"] == pytest.approx(0.4, rel=1e-12)
    assert out["peak_wheel_speed"] == 7.5


def test_inputs_at_interpolates_as_python_control():
    # inputs-held. input_output_response interpolates its inputs with
    # scipy's interp1d (linear, extrapolated past the ends); both fast
    # engines call inputs_at for that.
    times = np.array([0.0, 0.5, 2.0, 3.0])
    table = np.array([[1.0, 3.0, -1.0, 0.0], [0.0, 0.5, 0.5, 4.0]])
    reference = interp1d(times, table, fill_value="extrapolate")
    uin = np.empty(2)
    for t in (0.0, 0.2, 0.5, 1.1, 2.0, 2.75, 3.0, 3.2):
        inputs_at(t, times, table, uin)
        np.testing.assert_allclose(uin, reference(t), rtol=1e-14,
                                   atol=1e-14, err_msg=f"t = {t}")


def test_batch_final_error_is_the_true_distance():
    # batch-final-error-measured. With measurement noise the true
    # distance at the end (robot A's true posture) is not the measured
    # one; the interconnected loop of twr.simulate gives both.
    scenario = twr.paper_scenario().replace(
        horizon=1.0, robot=twr.RobotOptions(noise_std=(0.2, 0.2, 0.0),
                                      noise_seed=3))
    batch = twr.batch.simulate_batch([scenario], engine="generated")
    ref = twr.simulate(scenario)
    true_end = true_position_error(ref)[-1]
    assert abs(position_error(ref)[-1] - true_end) > 0.02
    assert batch.final_position_error[0] == pytest.approx(true_end,
                                                          rel=1e-4)
