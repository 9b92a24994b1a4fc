"""The linear block is written once, in `linear_update` / `linear_output`.

By hand on a two-state system, then the digital `TrackingController`
stepping the MRAC reference model (a `control.StateSpace`) through the
same two functions.
"""

import control as ct
import numpy as np

from mrac_control import twr
from mrac_control.kernel.kernel import (linear_output, linear_update,
                                        pack_linear)
from mrac_control.twr import stepping

#: x' = [[0, 1], [-2, -3]] x + [[0, 1], [1, 0]] u, y = x_1 + [0.5, 0.25] u.
SYSTEM = ct.ss([[0.0, 1.0], [-2.0, -3.0]], [[0.0, 1.0], [1.0, 0.0]],
               [[1.0, 0.0]], [[0.5, 0.25]])


def test_linear_equations_by_hand():
    theta = pack_linear(SYSTEM)
    x, u = np.array([1.0, 2.0]), np.array([3.0, -1.0])
    dx, y = np.empty(2), np.empty(1)
    linear_update(0.0, x, u, theta, dx)
    linear_output(0.0, x, u, theta, y)
    # x1' = x2 + u2 = 2 - 1; x2' = -2 - 6 + u1 = -5; y = 1 + 1.5 - 0.25
    np.testing.assert_array_equal(dx, [1.0, -5.0])
    np.testing.assert_array_equal(y, [2.25])


def test_the_digital_controller_steps_state_space_blocks_by_them(monkeypatch):
    calls = []

    def counted(equation):
        def call(t, x, u, theta, out):
            calls.append(equation.__name__)
            equation(t, x, u, theta, out)
        return call

    monkeypatch.setattr(stepping, "linear_update", counted(linear_update))
    monkeypatch.setattr(stepping, "linear_output", counted(linear_output))
    scenario = twr.paper_scenario().replace(xm0=[0.1, -0.2, 0.3])
    control = twr.TrackingController(scenario, 0.01)
    calls.clear()                             # the fingerprint's, if any
    control.step(0.0, [0.2, 3.0, 1.5], [0.0, 2.0, 0.0, 2.0, 0.5])
    assert sorted(set(calls)) == ["linear_output", "linear_update"]
    # zero-order hold of x_m' = Am x_m with r = 0: x_m(Ts) = exp(Am Ts) x_m(0)
    np.testing.assert_allclose(
        control.state["refmodel"],
        np.exp(np.array([-10.0, -2.0, -50.0]) * 0.01) * [0.1, -0.2, 0.3],
        rtol=1e-12)
