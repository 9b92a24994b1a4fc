"""The realistic robot A: wheel mapping, saturation, lag, slip, noise.

Numbers come from hand computation or closed-form solutions of the
block's ODE for constant commands, never from the code itself.
"""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control.twr import (RobotOptions, build_loop, paper_scenario,
                              realistic_robot, simulate)
from mrac_control.twr.models.wheels import (body_velocities,
                                            saturate_wheel_speeds,
                                            wheel_speeds)
from mrac_control.twr.metrics import signal, true_position_error
from mrac_control.twr.models.robot import ROBOT_OUTPUTS
import math

R, B = 0.1, 0.4  # wheel radius, track width of the hand computations


def constant_command(robot, horizon, u, r, x0, n=201):
    """Drive a robot block alone with constant (u_a, r_a)."""
    t = np.linspace(0.0, horizon, n)
    U = np.vstack([np.full(n, u), np.full(n, r)])
    return ct.input_output_response(
        robot, t, U, x0, solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})


# -- wheel mapping -----------------------------------------------------

def test_wheel_speeds_by_hand():
    # w_R = (u + b r / 2) / R = (1 + 0.4 * 0.5 / 2) / 0.1 = 11 rad/s,
    # w_L = (1 - 0.1) / 0.1 = 9 rad/s.
    w_R, w_L = wheel_speeds(1.0, 0.5, R, B)
    assert (w_R, w_L) == pytest.approx((11.0, 9.0))
    # back: u = R (w_R + w_L) / 2 = 1, r = R (w_R - w_L) / b = 0.5
    assert body_velocities(11.0, 9.0, R, B) == pytest.approx((1.0, 0.5))
    # turning on the spot: u = 0, r = 1 -> wheels +-2 rad/s
    assert wheel_speeds(0.0, 1.0, R, B) == pytest.approx((2.0, -2.0))


def test_wheel_mapping_round_trip_on_arrays():
    rng = np.random.default_rng(7)
    u, r = rng.normal(size=50), rng.normal(size=50)
    back = body_velocities(*wheel_speeds(u, r, 0.07, 0.33), 0.07, 0.33)
    np.testing.assert_allclose(back, (u, r), rtol=1e-12, atol=1e-12)


def test_saturation_by_hand():
    # (11, 9) rad/s against a limit of 10 rad/s:
    # clip -> (10, 9): u = 0.05 * 19 = 0.95, r = 0.1 * 1 / 0.4 = 0.25;
    # scale by 1.1 -> (10, 90/11): curvature r/u = 0.5 kept.
    clipped = saturate_wheel_speeds(11.0, 9.0, 10.0, "clip")
    assert clipped == pytest.approx((10.0, 9.0))
    assert body_velocities(*clipped, R, B) == pytest.approx((0.95, 0.25))
    scaled = saturate_wheel_speeds(11.0, 9.0, 10.0, "scale")
    assert scaled == pytest.approx((10.0, 90.0 / 11.0))
    u, r = body_velocities(*scaled, R, B)
    assert r / u == pytest.approx(0.5)
    # inside the limit nothing changes; negative speeds are limited too
    assert saturate_wheel_speeds(3.0, -4.0, 10.0) == pytest.approx((3.0, -4.0))
    assert saturate_wheel_speeds(-12.0, 5.0, 10.0) == pytest.approx((-10.0, 5.0))


def test_saturated_robot_moves_on_the_clipped_arc():
    # Constant command (1, 0.5) with limit 10 rad/s, clip: the robot
    # drives (0.95, 0.25), a circle of radius 3.8 m, from (0, 0, 0):
    # x = rho sin(r t), y = rho (1 - cos(r t)).
    robot = realistic_robot(RobotOptions(R, B, max_wheel_speed=10.0))
    resp = constant_command(robot, 4.0, 1.0, 0.5, np.zeros(3))
    t = resp.time
    rho = 0.95 / 0.25
    np.testing.assert_allclose(signal(resp, "x_a_true"),
                               rho * np.sin(0.25 * t), atol=1e-8)
    np.testing.assert_allclose(signal(resp, "y_a_true"),
                               rho * (1 - np.cos(0.25 * t)), atol=1e-8)
    np.testing.assert_allclose(signal(resp, "w_R"), 10.0)
    np.testing.assert_allclose(signal(resp, "w_L"), 9.0)


# -- velocity lag ------------------------------------------------------

def test_lag_step_response_is_first_order():
    # tau v' = v_cmd - v, v(0) = 0  ->  v(t) = v_cmd (1 - exp(-t / tau)),
    # one time constant per channel.
    tau_u, tau_r = 0.3, 0.1
    robot = realistic_robot(RobotOptions(time_constant=(tau_u, tau_r)))
    resp = constant_command(robot, 2.0, 1.5, 0.4, np.zeros(5))
    t = resp.time
    np.testing.assert_allclose(signal(resp, "u_a_true"),
                               1.5 * (1 - np.exp(-t / tau_u)), atol=1e-8)
    np.testing.assert_allclose(signal(resp, "r_a_true"),
                               0.4 * (1 - np.exp(-t / tau_r)), atol=1e-8)
    # the heading integrates r: psi = 0.4 (t - tau_r (1 - exp(-t / tau_r)))
    np.testing.assert_allclose(
        signal(resp, "psi_a_true"),
        0.4 * (t - tau_r * (1 - np.exp(-t / tau_r))), atol=1e-8)


def test_lag_starts_from_initial_velocity():
    opts = RobotOptions(time_constant=0.5, initial_velocity=(2.0, 0.0))
    resp = constant_command(realistic_robot(opts), 1.0, 0.0, 0.0,
                            opts.initial_state((0, 0, 0)))
    t = resp.time
    # decay from 2 m/s: x = 2 tau (1 - exp(-t / tau))
    np.testing.assert_allclose(signal(resp, "x_a_true"),
                               1.0 * (1 - np.exp(-t / 0.5)), atol=1e-8)


# -- slip --------------------------------------------------------------

def test_slip_scales_the_velocities_the_ground_sees():
    # slip (0.8, 0.9), command (1, 0.5): the robot drives (0.8, 0.45),
    # a circle of radius 0.8 / 0.45 m.
    robot = realistic_robot(RobotOptions(slip=(0.8, 0.9)))
    resp = constant_command(robot, 3.0, 1.0, 0.5, np.zeros(3))
    t = resp.time
    rho, w = 0.8 / 0.45, 0.45
    np.testing.assert_allclose(signal(resp, "x_a_true"), rho * np.sin(w * t),
                               atol=1e-8)
    np.testing.assert_allclose(signal(resp, "psi_a_true"), w * t, atol=1e-8)
    np.testing.assert_allclose(signal(resp, "u_a_true"), 0.8)
    # the wheels are commanded for the unslipped velocities
    np.testing.assert_allclose(signal(resp, "w_R"), 11.0)


# -- the robot in the loop ---------------------------------------------

def test_ideal_options_reproduce_the_kinematic_robot():
    scenario = paper_scenario()
    ideal = simulate(scenario, 3.0)
    default = simulate(scenario.replace(robot=RobotOptions()), 3.0)
    n = len(ideal.output_labels)
    np.testing.assert_allclose(default.outputs[:n], ideal.outputs, atol=1e-12)
    np.testing.assert_allclose(signal(default, "x_a_true"),
                               signal(ideal, "x_a"), atol=1e-12)


def test_loop_outputs_and_states():
    scenario = paper_scenario().replace(
        robot=RobotOptions(time_constant=0.2, initial_velocity=(0.5, 0.1)))
    loop, x0 = build_loop(scenario)
    labels = list(loop.output_labels)
    assert labels[-len(ROBOT_OUTPUTS):] == ROBOT_OUTPUTS
    states = list(loop.state_labels)
    i = states.index("robot_a_x_a_true")
    np.testing.assert_allclose(x0[i:i + 5], [0.2, 3.0, np.pi / 2, 0.5, 0.1])
    assert states[i + 3:i + 5] == ["robot_a_u_a_lag", "robot_a_r_a_lag"]


def test_measured_posture_is_true_posture_plus_the_seeded_noise():
    opts = RobotOptions(noise_std=(0.05, 0.03, 0.01), noise_spacing=0.1,
                        noise_seed=11)
    resp = simulate(paper_scenario().replace(robot=opts, output_spacing=0.05),
                    3.0)
    noise = opts.noise()(resp.time)
    for row, coord in enumerate(("x", "y", "psi")):
        np.testing.assert_allclose(
            signal(resp, f"{coord}_a") - signal(resp, f"{coord}_a_true"),
            noise[row], atol=1e-12)
    # the loop's error uses the measurement; the true error does not
    assert not np.allclose(np.hypot(signal(resp, "x_e"), signal(resp, "y_e")),
                           true_position_error(resp))
    # same seed -> same run; another seed -> another run
    again = simulate(paper_scenario().replace(robot=opts, output_spacing=0.05),
                    3.0)
    np.testing.assert_array_equal(again.outputs, resp.outputs)
    other = simulate(paper_scenario().replace(
        robot=opts.replace(noise_seed=12), output_spacing=0.05), 3.0)
    assert not np.allclose(other.outputs, resp.outputs)


def test_saturated_loop_never_exceeds_the_wheel_limit():
    # The paper's circle needs (2 +- 0.1) / 0.1 = 21 and 19 rad/s; the
    # initial 1 m offset asks for much more (up to ~50 rad/s without a
    # limit). With a 30 rad/s limit the commands must hit it and never
    # pass it; the lag with one time constant keeps the true wheel speeds
    # (a convex combination of past commands) inside too.
    # This loop winds up (y_e grows to 7.9 m by t = 10 s, u_a passes 100
    # times what the wheels deliver at t = 9.4 s and a gain reaches 100 at
    # t = 10.0 s); the guards of simulate are switched off to look at the
    # saturation alone.
    limit = 30.0
    opts = RobotOptions(R, B, max_wheel_speed=limit, time_constant=0.1)
    resp = simulate(paper_scenario().replace(robot=opts), 10.0,
                    windup_factor=None, guards=mc.Guards(gain_bound=None))
    w = np.vstack([signal(resp, "w_R"), signal(resp, "w_L")])
    assert np.all(np.abs(w) <= limit)
    assert np.sum(np.isclose(np.abs(w), limit)) > 10  # the limit was active
    true_w = np.vstack(wheel_speeds(signal(resp, "u_a_true"),
                                    signal(resp, "r_a_true"), R, B))
    assert np.all(np.abs(true_w) <= limit * (1 + 1e-9))
    free = simulate(paper_scenario().replace(
        robot=opts.replace(max_wheel_speed=None)), 10.0)
    assert np.abs(signal(free, "w_R")).max() > 1.3 * limit


# -- bad options -------------------------------------------------------

@pytest.mark.parametrize("field, value, error", [
    ("wheel_radius", 0.0, ValueError),
    ("wheel_radius", -0.1, ValueError),
    ("track_width", np.inf, ValueError),
    ("track_width", "wide", TypeError),
    ("max_wheel_speed", 0.0, ValueError),
    ("max_wheel_speed", np.nan, ValueError),
    ("saturation", "soft", ValueError),
    ("time_constant", 0.0, ValueError),
    ("time_constant", -1.0, ValueError),
    ("time_constant", (0.1, 0.0), ValueError),
    ("time_constant", (0.1, 0.2, 0.3), ValueError),
    ("slip", 0.0, ValueError),
    ("slip", (1.0, np.inf), ValueError),
    ("noise_std", -0.1, ValueError),
    ("noise_std", (0.1, 0.1), ValueError),
    ("noise_std", (0.1, -0.1, 0.1), ValueError),
    ("noise_spacing", 0.0, ValueError),
    ("noise_seed", -1, TypeError),
    ("noise_seed", 1.5, TypeError),
    ("noise_interpolation", "spline", ValueError),
    ("initial_velocity", (1.0,), ValueError),
])
def test_bad_option_names_the_field(field, value, error):
    with pytest.raises(error, match=f"^{field}"):
        RobotOptions(**{field: value}).check()


def test_initial_velocity_beyond_the_limit_is_rejected():
    # checked when the options are created, not when they are used
    with pytest.raises(ValueError, match="^initial_velocity"):
        RobotOptions(R, B, max_wheel_speed=10.0, time_constant=0.1,
                     initial_velocity=(1.5, 0.0))  # needs 15 rad/s


def test_scenario_rejects_a_non_options_robot():
    with pytest.raises(TypeError, match="^robot"):
        paper_scenario().replace(robot={"time_constant": 0.1}).check()
    with pytest.raises(TypeError, match="^options"):
        realistic_robot({"time_constant": 0.1})


# ----------------------------------------------------------------------
# The realistic robot's right-hand side at a general point, by hand.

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
