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


def test_conditional_integration_freezes_only_what_winds_up():
    # kp = (0.5, 2), ki = (3, 0.7), limits 2 m/s and 1 rad/s; a channel
    # stops integrating only when its raw command d + kp e + ki z is past
    # the limit AND its error e pushes it further (same sign)
    loop = velocity_pi_loop(kp=[0.5, 2.0], ki=[3.0, 0.7],
                            limits=CommandLimits(speed=2.0, turn_rate=1.0))
    # speed: raw 2.5 + 0.5 (-0.2) + 3 (0.5) = 3.9 > 2 but e = -0.2 pulls
    # it back: integrates. turn: e = 0
    np.testing.assert_allclose(loop.dynamics(0.0, [0.5, 0.0],
                                             [2.5, 0.0, 2.7, 0.0]),
                               [-0.2, 0.0], atol=1e-15)
    # turn: raw -0.5 + 2 (-0.5) + 0.7 (-1) = -2.2 < -1 with e = -0.5:
    # frozen below the negative limit too
    np.testing.assert_allclose(loop.dynamics(0.0, [0.0, -1.0],
                                             [0.0, -0.5, 0.0, 0.0]),
                               [0.0, 0.0], atol=1e-15)
    # speed: raw 1.6 + 0.5 (0.8) = 2 exactly at the limit: not past it
    np.testing.assert_allclose(loop.dynamics(0.0, [0.0, 0.0],
                                             [1.6, 0.0, 0.8, 0.0]),
                               [0.8, 0.0], atol=1e-15)
    # without limits nothing freezes, however large the command
    free = velocity_pi_loop(kp=[0.5, 2.0], ki=[3.0, 0.7])
    np.testing.assert_allclose(free.dynamics(0.0, [9.0, -9.0],
                                             [5.0, -5.0, 1.0, 1.0]),
                               [4.0, -6.0], atol=1e-15)


def test_inner_loop_block_is_the_named_loop_at_rest():
    from mrac_control.twr.control.inner_loop import (PI_GAINS,
                                                     inner_loop_block)

    assert inner_loop_block(None) == (None, None)
    block, z0 = inner_loop_block("pi")
    np.testing.assert_array_equal(z0, [0.0, 0.0])        # zero integrators
    # the default gains kp = (0.5, 1), ki = (10, 20), by hand
    assert PI_GAINS == {"kp": (0.5, 1.0), "ki": (10.0, 20.0)}
    z, u = np.array([0.1, -0.2]), np.array([1.0, 0.5, 0.8, 0.3])
    np.testing.assert_allclose(block.output(0.0, z, u),
                               [1.0 + 0.5 * 0.2 + 10 * 0.1,
                                0.5 + 1.0 * 0.2 + 20 * -0.2], rtol=1e-13)


def test_the_outputs_an_inner_loop_adds_to_the_tracking_loop():
    from mrac_control.twr.control.inner_loop import inner_loop_outputs

    assert inner_loop_outputs(None) == []
    assert inner_loop_outputs("pi") == ["u_d", "r_d"]          # the demand
    assert inner_loop_outputs("adaptive") == ["u_d", "r_d", "Lambda_u",
                                              "Lambda_r"]
