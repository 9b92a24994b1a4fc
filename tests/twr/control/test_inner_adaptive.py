"""The adaptive inner loop's reference model, gradient and projection.

By hand, on `velocity_adaptive_loop` with the lag a = 4, learning rates
(2, 3) and efficiency bounds (0.5, 2), so gains k in [1/2, 2]: states
x = (u_m, r_m, k_u, k_r, u_f, r_f), inputs u = (u_d, r_d, u_a, r_a).
Without limits the settling gate is open (weight 1) and the law is
u_m' = a (d - u_m), k' = -gamma (v - u_m) d, u_f' = a (v - u_f), the
command k d with k clamped to its bounds, whose rate is zeroed when it
would leave them (the projection).
"""

import numpy as np
import pytest

from mrac_control.twr.control.inner_adaptive import velocity_adaptive_loop
from mrac_control.twr.models.limits import CommandLimits


def loop(**kwargs):
    return velocity_adaptive_loop(bandwidth=4.0, gamma=(2.0, 3.0),
                                  efficiency_bounds=(0.5, 2.0), **kwargs)


def test_reference_model_gradient_and_filter_inside_the_bounds():
    block = loop()
    assert block.state_labels == ["u_m", "r_m", "k_u", "k_r", "u_f", "r_f"]
    x = np.array([0.5, 0.2, 1.2, 0.8, 0.4, 0.1])
    u = np.array([1.0, 0.5, 0.7, 0.3])
    # u_m' = 4 (1 - 0.5), r_m' = 4 (0.5 - 0.2); errors v - model 0.2, 0.1:
    # k_u' = -2 (0.2) 1, k_r' = -3 (0.1) 0.5; u_f' = 4 (0.7 - 0.4), ...
    np.testing.assert_allclose(block.dynamics(0.0, x, u),
                               [2.0, 1.2, -0.4, -0.15, 1.2, 0.8], atol=1e-14)
    np.testing.assert_allclose(block.output(0.0, x, u),
                               [1.2, 0.4, 1 / 1.2, 1 / 0.8], rtol=1e-14)


@pytest.mark.parametrize("k_u, u_m, rate", [
    (2.5, 0.9, 0.0),     # above k_max, error -0.2 pushes it up: held
    (2.5, 0.5, -0.4),    # above k_max, error 0.2 brings it down: kept
    (2.0, 0.9, 0.0),     # exactly on k_max, pushed out: held
    (0.3, 0.5, 0.0),     # below k_min, error 0.2 pushes it down: held
    (0.3, 0.9, 0.4),     # below k_min, error -0.2 brings it up: kept
])
def test_the_projection_holds_a_gain_only_where_it_would_leave(k_u, u_m, rate):
    block = loop()
    x = np.array([u_m, 0.0, k_u, 1.0, 0.7, 0.0])
    u = np.array([1.0, 0.0, 0.7, 0.0])
    dx = block.dynamics(0.0, x, u)
    assert dx[2] == pytest.approx(rate, abs=1e-14)
    assert dx[0] == pytest.approx(4.0 * (1.0 - u_m), abs=1e-14)
    # the gain in use is clamped: command and learned efficiency
    k = min(max(k_u, 0.5), 2.0)
    np.testing.assert_allclose(block.output(0.0, x, u)[[0, 2]], [k, 1 / k],
                               rtol=1e-14)


def test_under_a_limit_the_reference_model_follows_the_realised_demand():
    # k_u = 1.5, d = 1 asks 1.5 m/s of a 1 m/s limit: the command is
    # clipped to 1, which realises the demand 1 / 1.5; the model follows it
    block = loop(limits=CommandLimits(speed=1.0, turn_rate=5.0))
    x = np.array([0.2, 0.0, 1.5, 1.0, 0.3, 0.0])
    u = np.array([1.0, 0.0, 0.3, 0.0])
    dx = block.dynamics(0.0, x, u)
    assert dx[0] == pytest.approx(4.0 * (1.0 / 1.5 - 0.2), abs=1e-14)
    assert dx[4] == pytest.approx(4.0 * (0.3 - 0.3), abs=1e-14)
    assert block.output(0.0, x, u)[0] == pytest.approx(1.0, abs=1e-14)
