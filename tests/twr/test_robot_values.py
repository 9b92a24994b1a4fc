"""The realistic robot's right-hand side at a general point, by hand."""

import math

import numpy as np

from mrac_control.twr import RobotOptions, realistic_robot


def test_unlimited_robot_moves_with_its_command():
    R, b = 0.12, 0.5
    robot = realistic_robot(RobotOptions(wheel_radius=R, track_width=b))
    x = np.array([1.0, -2.0, 0.6])
    u = np.array([1.5, -0.4])                   # u_a, r_a, different
    np.testing.assert_allclose(robot.dynamics(0.0, x, u),
                               [1.5 * math.cos(0.6), 1.5 * math.sin(0.6), -0.4],
                               rtol=1e-13)
    w_R, w_L = (1.5 + b * -0.4 / 2) / R, (1.5 - b * -0.4 / 2) / R
    values = robot.output(0.0, x, u)
    np.testing.assert_allclose(values[:6], np.r_[x, x])
    np.testing.assert_allclose(values[6:], [1.5, -0.4, w_R, w_L], rtol=1e-13)


def test_slip_scales_the_ground_velocities():
    robot = realistic_robot(RobotOptions(slip=(0.8, 0.5)))
    x = np.array([0.0, 0.0, 0.0])
    dx = robot.dynamics(0.0, x, [2.0, 1.0])
    np.testing.assert_allclose(dx, [1.6, 0.0, 0.5], rtol=1e-13)
