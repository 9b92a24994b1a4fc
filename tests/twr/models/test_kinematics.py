"""The unicycle (paper eqs. 3-8) is written once, in `unicycle_rates`.

Its value at a chosen state by hand, then each robot -- kinematic,
realistic (with and without its velocity lag), dynamic and the PI
cascade -- moving its posture by that one function: with the function
replaced, every robot's posture derivative follows the replacement; the
realistic robot reports as its true velocities the ones its posture
moves by.
"""

import math

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.models import dynamic, kinematics, robot
from mrac_control.twr.models.dynamic import DynamicOptions, pi_robot_a
from mrac_control.twr.models.kinematics import unicycle_rates
from mrac_control.twr.models.robot import RobotOptions, realistic_robot

#: A posture heading 60 degrees and body velocities (u, r).
PSI, U, R = math.pi / 3, 2.0, 0.7
#: x' = u cos 60 deg = 1, y' = u sin 60 deg = sqrt(3), psi' = r.
BY_HAND = [1.0, math.sqrt(3.0), 0.7]


def test_unicycle_rates_by_hand():
    dx = np.full(5, 9.0)
    unicycle_rates(U, R, PSI, dx)
    np.testing.assert_allclose(dx[:3], BY_HAND, rtol=1e-15)
    assert list(dx[3:]) == [9.0, 9.0]         # only the posture is written


def _posture_rates():
    """Each robot's posture derivative at psi = PSI, moving at (U, R)."""
    lagged = realistic_robot(RobotOptions(time_constant=0.2))
    cascade = pi_robot_a(DynamicOptions(), DynamicOptions(), 20.0)
    torques = [0.3, -0.1]                     # do not move the posture
    return {
        "kinematic": twr.unicycle("a").dynamics(0.0, [1.0, 2.0, PSI], [U, R]),
        "realistic": realistic_robot().dynamics(0.0, [1.0, 2.0, PSI], [U, R]),
        "lagged": lagged.dynamics(0.0, [1.0, 2.0, PSI, U, R], [5.0, -1.0]),
        "dynamic": twr.dynamic_robot().dynamics(
            0.0, [1.0, 2.0, PSI, U, R], torques),
        "cascade": cascade.dynamics(0.0, [1.0, 2.0, PSI, U, R, 0.1, 0.2],
                                    [1.0, 0.0]),
    }


def test_every_robot_moves_by_the_unicycle():
    for name, rates in _posture_rates().items():
        np.testing.assert_allclose(rates[:3], BY_HAND, rtol=1e-14,
                                   err_msg=name)


def test_every_robot_calls_the_one_function(monkeypatch):
    def arguments(speed, turn_rate, heading, dx):   # a visible stand-in
        dx[0], dx[1], dx[2] = speed, turn_rate, -heading

    for module in (kinematics, robot, dynamic):
        assert module.unicycle_rates is unicycle_rates
        monkeypatch.setattr(module, "unicycle_rates", arguments)
    for name, rates in _posture_rates().items():
        np.testing.assert_allclose(rates[:3], [U, R, -PSI], rtol=1e-14,
                                   err_msg=name)


@pytest.mark.parametrize("heading", [0.0, math.pi / 2, math.pi, -3.0])
def test_unicycle_rates_on_the_axes(heading):
    dx = np.zeros(3)
    unicycle_rates(1.5, -0.4, heading, dx)
    # the velocity has length u and points along the heading
    np.testing.assert_allclose(math.hypot(dx[0], dx[1]), 1.5, rtol=1e-15)
    np.testing.assert_allclose(math.atan2(dx[1], dx[0]),
                               math.atan2(math.sin(heading),
                                          math.cos(heading)), atol=1e-15)
    assert dx[2] == -0.4


@pytest.mark.parametrize("time_constant", [None, 0.2])
def test_realistic_robot_reports_the_velocities_it_moves_by(time_constant):
    # slip (0.8, 0.5) on (1, 0.4): the ground sees u = 0.8, r = 0.2, so
    # x' = 0.8 cos 60 deg = 0.4, y' = 0.8 sin 60 deg, psi' = 0.2
    block = realistic_robot(RobotOptions(slip=(0.8, 0.5),
                                         time_constant=time_constant))
    posture = [1.0, 2.0, PSI]
    x, u = ((posture, [1.0, 0.4]) if time_constant is None
            else (posture + [1.0, 0.4], [3.0, -2.0]))
    np.testing.assert_allclose(block.dynamics(0.0, x, u)[:3],
                               [0.4, 0.4 * math.sqrt(3.0), 0.2], rtol=1e-14)
    true_velocities = block.output(0.0, x, u)[6:8]   # u_a_true, r_a_true
    np.testing.assert_allclose(true_velocities, [0.8, 0.2], rtol=1e-14)
