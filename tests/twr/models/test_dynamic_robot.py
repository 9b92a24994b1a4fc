"""The torque-driven robot against hand derivations, and the cascade."""

import control as ct
import numpy as np
import pytest

from mrac_control import twr
from mrac_control.engine.codegen import LoopCode
from mrac_control.blocks.gains import initial_state
from mrac_control.twr import dynamic_robot_a
from mrac_control.twr.models.dynamic import DynamicOptions, dynamic_robot

from _compiled import assert_step_matches
import math
from mrac_control.twr.models.dynamic import (DYNAMIC_EXTRA_OUTPUTS,
                                             DynamicOptions, dynamic_robot,
                                             pi_robot_a, velocity_pi,
                                             wheel_torques)

TIGHT = {"rtol": 1e-10, "atol": 1e-12}
R, B = 0.1, 0.4


def run(options, torques, horizon, x0=(0, 0, 0, 0, 0), n=401):
    robot = dynamic_robot(options)
    t = np.linspace(0.0, horizon, n)
    U = np.outer(torques, np.ones_like(t))
    return ct.input_output_response(robot, t, U, list(x0),
                                    solve_ivp_kwargs=TIGHT)


def test_zero_torque_without_friction_keeps_energy_and_circles():
    opts = DynamicOptions(mass=8.0, inertia=0.3)
    v, w, T = 1.5, 0.6, 4.0
    r = run(opts, [0.0, 0.0], T, x0=(0, 0, 0, v, w))
    energy = 0.5 * 8.0 * r.states[3] ** 2 + 0.5 * 0.3 * r.states[4] ** 2
    np.testing.assert_allclose(energy, energy[0], rtol=1e-12)
    want = [v / w * np.sin(w * T), v / w * (1 - np.cos(w * T)), w * T]
    np.testing.assert_allclose(r.states[:3, -1], want, rtol=1e-8)


def test_energy_balance_under_torque():
    # dE/dt = tau_R w_R + tau_L w_L, w_{R,L} = (v +- b w / 2) / R.
    opts = DynamicOptions(mass=8.0, inertia=0.3)
    tau = np.array([0.4, 0.1])
    r = run(opts, tau, 3.0, n=3001)
    v, w = r.states[3], r.states[4]
    energy = 0.5 * 8.0 * v ** 2 + 0.5 * 0.3 * w ** 2
    power = tau[0] * (v + B * w / 2) / R + tau[1] * (v - B * w / 2) / R
    np.testing.assert_allclose(energy[-1] - energy[0],
                               np.trapezoid(power, r.time), rtol=1e-6)


def test_steady_velocities_with_friction():
    # m v' = (tau_R + tau_L)/R - d_v v: v(t) = v_ss (1 - exp(-d_v t / m)).
    opts = DynamicOptions(mass=10.0, inertia=0.5, friction_v=5.0,
                          friction_w=0.2)
    tau = np.array([0.3, 0.2])
    T = 2.0
    r = run(opts, tau, T)
    v_ss = tau.sum() / (R * 5.0)
    w_ss = B * (tau[0] - tau[1]) / (2 * R * 0.2)
    np.testing.assert_allclose(r.states[3, -1],
                               v_ss * (1 - np.exp(-5.0 * T / 10.0)), rtol=1e-8)
    np.testing.assert_allclose(r.states[4, -1],
                               w_ss * (1 - np.exp(-0.2 * T / 0.5)), rtol=1e-8)
    r = run(opts, tau, 40.0)       # 20 time constants of v, 16 of w
    np.testing.assert_allclose(r.states[3:, -1], [v_ss, w_ss], rtol=1e-6)


def test_wheel_speeds_of_a_constant_turn():
    # No torque, no friction: v, omega constant, so the wheels turn at
    # (v +- b omega / 2) / R for ever.
    r = run(DynamicOptions(), [0.0, 0.0], 2.0, x0=(0, 0, 0, 1.2, 0.5))
    labels = list(r.output_labels)
    np.testing.assert_allclose(r.outputs[labels.index("w_R")],
                               (1.2 + B * 0.5 / 2) / R, rtol=1e-12)
    np.testing.assert_allclose(r.outputs[labels.index("w_L")],
                               (1.2 - B * 0.5 / 2) / R, rtol=1e-12)


def test_payload_changes_the_acceleration_at_its_time():
    # Straight push F = 2 tau / R from rest: v = F t / m1, then slope F / m2.
    opts = DynamicOptions(mass=10.0, payload=((1.0, 30.0, 1.5),))
    r = run(opts, [0.5, 0.5], 2.0)
    F = 1.0 / R
    np.testing.assert_allclose(r.states[3, -1], F / 10.0 + F / 30.0, rtol=1e-8)


def test_torque_limit_clips():
    opts = DynamicOptions(mass=10.0, max_torque=0.2)
    r = run(opts, [1.0, -1.0], 1.0)
    labels = list(r.output_labels)
    assert r.outputs[labels.index("tau_R_applied"), -1] == 0.2
    np.testing.assert_allclose(r.states[4, -1], B / (2 * R) * 0.4 / 0.5,
                               rtol=1e-8)


def cascade_error(bandwidth, inner="pi", horizon=5.0):
    sc = twr.paper_scenario()
    blocks = twr.controller_blocks("lqr", sc)
    robot = twr.DynamicRobot(inner=inner, bandwidth=bandwidth)
    loop = twr.tracking_loop(*blocks.blocks, robot_a=robot.block())
    x0 = initial_state(loop, {"robot_a": robot.initial_state(sc.posture_a),
                              "robot_b": sc.posture_b})
    t = twr.time_points(sc, horizon)
    U = np.vstack([np.full_like(t, 2.0), np.full_like(t, 0.5)])
    r = ct.input_output_response(loop, t, U, x0, solve_ivp_kwargs=TIGHT)
    k = twr.simulate(sc, horizon=horizon, controller="lqr", **TIGHT)
    return np.abs(r.outputs[:3] - k.outputs[:3]).max()


@pytest.mark.parametrize("inner, bound", [("pi", 0.01), ("mrac", 0.03)])
def test_cascade_tends_to_the_kinematic_loop_as_the_inner_loop_gets_fast(
        inner, bound):
    # A faster inner loop follows the commands more closely (singular
    # perturbation): the adaptive loop's first-order model lags by about
    # 1 / bandwidth, so 4x the bandwidth leaves about 1/4 of the
    # difference; the PI loop's second-order response converges faster.
    slow, fast = cascade_error(25.0, inner), cascade_error(100.0, inner)
    assert fast < bound
    assert fast < slow / 3


def test_generated_rhs_of_the_cascade(rng):
    sc = twr.paper_scenario()
    blocks = twr.controller_blocks("kanayama_i", sc)
    loop = twr.tracking_loop(*blocks.blocks, robot_a=dynamic_robot_a(
        DynamicOptions(max_torque=2.0, friction_v=1.0,
                       payload=((2.0, 20.0, 1.0),))))
    code = LoopCode(loop)
    theta = code.theta({}, 50.0)
    module = code.module(False)
    for t in (0.5, 3.0):
        z = rng.normal(size=loop.nstates)
        u = np.array([2.0, 0.5])
        assert_step_matches(module, theta, loop, t, z, u)


@pytest.mark.parametrize("kwargs, name", [
    ({"mass": -1.0}, "mass"), ({"inertia": 0.0}, "inertia"),
    ({"max_torque": 0.0}, "max_torque"), ({"friction_v": -0.1}, "friction_v"),
    ({"payload": ((2.0, 5.0, 1.0), (1.0, 5.0, 1.0))}, r"payload\[1\]"),
    ({"payload": ((1.0, -5.0, 1.0),)}, r"payload\[0\]")])
def test_bad_input_names_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        DynamicOptions(**kwargs)


def test_dynamic_robot_runs_under_a_digital_controller():
    # The sampled loop holds the commands for Ts: it tends to the
    # continuous loop as Ts -> 0 (first order in Ts, zero-order hold).
    sc = twr.paper_scenario().replace(horizon=5.0, robot=twr.DynamicRobot())
    cont = twr.simulate(sc, controller="lqr", **TIGHT)
    labels = list(cont.output_labels)

    def gap(Ts):
        r = twr.simulate(sc, controller="lqr", sample_time=Ts)
        return max(np.abs(np.interp(cont.time, r.time,
                                    r.outputs[list(r.output_labels).index(k)])
                          - cont.outputs[labels.index(k)]).max()
                   for k in ("x_e", "y_e"))
    coarse, fine = gap(0.02), gap(0.005)
    assert fine < 0.4 * coarse
    assert fine < 0.01


# ----------------------------------------------------------------------
# The torque-driven robot, its PI loop and the cascade, by hand.
#
# Each right-hand side at a general point (heading not zero, both
# velocities and both torques different, friction on), so that an index
# or a sign that the symmetric cases hide shows; the documented defaults;
# the payload switch exactly at its time; the torque limit's boundary.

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
