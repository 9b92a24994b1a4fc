"""The inner PI velocity loop by its formula, both channels different."""

import numpy as np

from mrac_control.twr.control.inner_loop import velocity_pi_loop
from mrac_control.twr.models.limits import CommandLimits


def test_pi_loop_output_and_update_by_hand():
    kp, ki = np.array([0.5, 2.0]), np.array([3.0, 0.7])
    loop = velocity_pi_loop(kp=kp, ki=ki)
    assert loop.name == "inner" and loop.state_labels == ["z_u", "z_r"]
    assert loop.input_labels == ["u_d", "r_d", "u_a_true", "r_a_true"]
    assert loop.output_labels == ["u_a", "r_a"]
    z = np.array([0.2, -0.4])
    u = np.array([1.5, 0.3, 1.1, 0.6])          # demands, then measured
    e = u[:2] - u[2:]
    np.testing.assert_allclose(loop.output(0.0, z, u), u[:2] + kp * e + ki * z,
                               rtol=1e-13)
    np.testing.assert_allclose(loop.dynamics(0.0, z, u), e, rtol=1e-13)


def test_limited_pi_loop_freezes_only_the_winding_channel():
    loop = velocity_pi_loop(kp=[0.5, 2.0], ki=[3.0, 0.7],
                            limits=CommandLimits(speed=2.0, turn_rate=1.0))
    z = np.array([0.2, -0.4])
    # speed command 1.5 + 0.5 * 1.4 + 0.6 = 2.8 > 2 with e_u > 0: frozen;
    # turn command 0.3 + 2 * -0.3 - 0.28 = -0.58 inside: integrates
    u = np.array([1.5, 0.3, 0.1, 0.6])
    np.testing.assert_allclose(loop.dynamics(0.0, z, u), [0.0, -0.3], atol=1e-15)
    c = loop.output(0.0, z, u)
    assert abs(c[0]) <= 2.0 + 1e-12
