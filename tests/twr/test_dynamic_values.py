"""The torque-driven robot, its PI loop and the cascade, by hand.

Each right-hand side at a general point (heading not zero, both
velocities and both torques different, friction on), so that an index
or a sign that the symmetric cases hide shows; the documented defaults;
the payload switch exactly at its time; the torque limit's boundary.
"""

import math

import numpy as np
import pytest

from mrac_control.twr import dynamic_robot_a
from mrac_control.twr.models.dynamic import (DYNAMIC_EXTRA_OUTPUTS,
                                             DynamicOptions, dynamic_robot,
                                             pi_robot_a, velocity_pi,
                                             wheel_torques)

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")

OPTS = DynamicOptions(mass=8.0, inertia=0.3, wheel_radius=0.12,
                      track_width=0.5, friction_v=0.7, friction_w=0.2)
X = np.array([1.0, -2.0, 0.6, 0.8, -0.4])
TAU = np.array([1.5, -0.5])


def hand_rhs(x, tau, o, mass=None, inertia=None):
    m = o.mass if mass is None else mass
    inertia = o.inertia if inertia is None else inertia
    R, b = o.wheel_radius, o.track_width
    force = (tau[0] + tau[1]) / R
    moment = b * (tau[0] - tau[1]) / (2 * R)
    return np.array([x[3] * math.cos(x[2]), x[3] * math.sin(x[2]), x[4],
                     (force - o.friction_v * x[3]) / m,
                     (moment - o.friction_w * x[4]) / inertia])


def test_derivative_and_outputs_at_a_general_point():
    sys = dynamic_robot(OPTS)
    np.testing.assert_allclose(sys.dynamics(0.0, X, TAU), hand_rhs(X, TAU, OPTS),
                               rtol=1e-13)
    y = sys.output(0.0, X, TAU)
    R, b = OPTS.wheel_radius, OPTS.track_width
    np.testing.assert_allclose(y[:5], X)
    np.testing.assert_allclose(y[5:7], [(X[3] + b * X[4] / 2) / R,
                                        (X[3] - b * X[4] / 2) / R], rtol=1e-13)
    np.testing.assert_allclose(y[7:], TAU)


def test_documented_defaults_and_labels():
    o = DynamicOptions()
    assert (o.mass, o.inertia, o.wheel_radius, o.track_width, o.friction_v,
            o.friction_w, o.max_torque, o.payload) == (10.0, 0.5, 0.1, 0.4,
                                                      0.0, 0.0, None, ())
    sys = dynamic_robot()
    assert sys.name == "dynamic"
    assert sys.input_labels == ["tau_R", "tau_L"]
    states = ["x_a_true", "y_a_true", "psi_a_true", "u_a_true", "r_a_true"]
    assert sys.state_labels == states
    assert sys.output_labels == states + ["w_R", "w_L", "tau_R_applied",
                                          "tau_L_applied"]
    assert DYNAMIC_EXTRA_OUTPUTS == ["w_R", "w_L", "tau_R_applied",
                                     "tau_L_applied"]
    np.testing.assert_allclose(sys.dynamics(0.0, X, TAU),
                               hand_rhs(X, TAU, o), rtol=1e-13)
    pi = velocity_pi()
    assert pi.name == "velocity_pi" and pi.params["pi_bandwidth"] == 20.0
    assert pi.input_labels == ["u_a", "r_a", "u_a_true", "r_a_true"]
    assert pi.state_labels == ["z_v", "z_w"]
    assert pi.output_labels == ["tau_R", "tau_L"]
    values = o.values()
    assert values["max_torque"] == 0.0
    np.testing.assert_array_equal(values["payload"], [[0.0, 10.0, 0.5]])


def test_wheel_torques_invert_force_and_moment():
    R, b = 0.12, 0.5
    tau_R, tau_L = wheel_torques(3.0, -0.8, R, b)
    assert (tau_R + tau_L) / R == pytest.approx(3.0, rel=1e-14)
    assert b * (tau_R - tau_L) / (2 * R) == pytest.approx(-0.8, rel=1e-14)


def test_payload_switches_exactly_at_its_time():
    o = DynamicOptions(mass=8.0, inertia=0.3, friction_v=0.7,
                       payload=((2.0, 12.0, 0.9), (5.0, 6.0, 0.2)))
    sys = dynamic_robot(o)
    for t, m, inertia in ((1.999, 8.0, 0.3), (2.0, 12.0, 0.9),
                          (4.0, 12.0, 0.9), (5.0, 6.0, 0.2), (9.0, 6.0, 0.2)):
        np.testing.assert_allclose(sys.dynamics(t, X, TAU),
                                   hand_rhs(X, TAU, o, m, inertia), rtol=1e-13)
    with pytest.raises(ValueError, match=r"^payload\[1\]: times must increase"):
        DynamicOptions(payload=((2.0, 1.0, 1.0), (2.0, 1.0, 1.0)))
    with pytest.raises(ValueError, match=r"^payload\[0\]: must be > 0"):
        DynamicOptions(payload=((0.0, 1.0, 1.0),))
    with pytest.raises(TypeError, match=r"^payload\[0\]: expected \(time"):
        DynamicOptions(payload=((1.0, 1.0),))
    with pytest.raises(TypeError, match="^options: expected a DynamicOptions"):
        dynamic_robot({"mass": 1.0})


def test_torque_limit_at_and_beyond_its_value():
    sys = dynamic_robot(DynamicOptions(max_torque=1.5))
    y = sys.output(0.0, X, [1.5, -1.5])
    np.testing.assert_array_equal(y[7:], [1.5, -1.5])
    y = sys.output(0.0, X, [4.0, -0.2])
    np.testing.assert_array_equal(y[7:], [1.5, -0.2])
    o = DynamicOptions()
    np.testing.assert_allclose(sys.dynamics(0.0, X, [4.0, -9.0]),
                               hand_rhs(X, [1.5, -1.5], o), rtol=1e-13)


def hand_pi(u_cmd, vel, z, o, wc):
    """The PI torques of `velocity_pi`'s docstring."""
    force = o.mass * (2 * wc * (u_cmd[0] - vel[0]) + wc ** 2 * z[0]) \
        + o.friction_v * vel[0]
    moment = o.inertia * (2 * wc * (u_cmd[1] - vel[1]) + wc ** 2 * z[1]) \
        + o.friction_w * vel[1]
    R, b = o.wheel_radius, o.track_width
    return np.array([R / 2 * (force + 2 * moment / b),
                     R / 2 * (force - 2 * moment / b)])


def test_velocity_pi_torques_and_integrators():
    wc = 7.0
    pi = velocity_pi(OPTS, wc)
    z = np.array([0.3, -0.1])
    u = np.array([1.0, 0.5, 0.8, -0.4])         # commands, then measured
    np.testing.assert_allclose(pi.output(0.0, z, u),
                               hand_pi(u[:2], u[2:], z, OPTS, wc), rtol=1e-13)
    np.testing.assert_allclose(pi.dynamics(0.0, z, u), [0.2, 0.9], rtol=1e-13)


def test_cascade_is_the_pi_driving_the_robot():
    true = DynamicOptions(mass=11.0, inertia=0.45, wheel_radius=0.12,
                          track_width=0.5, friction_v=0.3, friction_w=0.1)
    wc = 6.0
    cascade = pi_robot_a(true, OPTS, wc)
    x = np.concatenate([X, [0.3, -0.1]])
    cmd = np.array([1.0, 0.5])
    tau = hand_pi(cmd, X[3:5], x[5:], OPTS, wc)
    expected = np.concatenate([hand_rhs(X, tau, true),
                               [cmd[0] - X[3], cmd[1] - X[4]]])
    np.testing.assert_allclose(cascade.dynamics(0.0, x, cmd), expected,
                               rtol=1e-12)
    y = cascade.output(0.0, x, cmd)
    np.testing.assert_allclose(y[:5], X)
    np.testing.assert_allclose(y[7:], tau, rtol=1e-12)
    assert cascade.name == "robot_a"
    robot = dynamic_robot_a(true, nominal=OPTS, bandwidth=wc)
    np.testing.assert_allclose(robot.dynamics(0.0, x, cmd), expected,
                               rtol=1e-12)
