"""The adaptive inner velocity loop against hand derivations and theorems."""

import warnings

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.blocks.law import adaptive_law
from mrac_control.kernel.kernel import with_param_prefix
from mrac_control.blocks.gains import initial_state
from mrac_control.twr.models.velocity_mrac import (velocity_model, velocity_mrac,
                                                   wrench_torques)
from mrac_control.engine.response import input_output_response
from mrac_control.twr.models.cascade import DYNAMIC_OUTPUTS

from _compiled import assert_step_matches

TIGHT = {"rtol": 1e-10, "atol": 1e-12}
NOMINAL = twr.DynamicOptions(mass=10.0, inertia=0.5, friction_v=2.0,
                             friction_w=0.1)


def velocity_loop(true, nominal=NOMINAL, bandwidth=20.0, gamma=None):
    """The dynamic robot closed by the adaptive velocity loop."""
    robot = twr.dynamic_robot(true)
    inner = velocity_mrac(nominal, bandwidth, gamma)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Unused output", UserWarning)
        return ct.interconnect([robot, inner], inputs=["u_a", "r_a"],
                               outputs=["u_a_true", "r_a_true"], name="vl")


def run(loop, t, U, **kwargs):
    return input_output_response(loop, t, U, initial_state(loop),
                                      max_steps=10 ** 6, **(kwargs or TIGHT))


def states(response, *labels):
    names = list(response.state_labels)
    return np.array([response.states[names.index(label)] for label in labels])


def test_velocity_model_is_the_robots_own_derivative():
    # (v, omega)' of dynamic_robot under torques from (F, M), by the
    # robot's equations, equals A z + B (F, M).
    A, B = velocity_model(NOMINAL)
    robot = twr.dynamic_robot(NOMINAL)
    wrench = wrench_torques(NOMINAL.wheel_radius, NOMINAL.track_width)
    z, w = np.array([1.3, -0.4]), np.array([7.0, -0.8])
    tau = wrench.output(0.0, [], w)
    dx = robot.dynamics(0.0, np.r_[0.0, 0.0, 0.3, z], tau)
    np.testing.assert_allclose(dx[3:], A @ z + B @ w, rtol=1e-14)
    # and by hand: m v' = F - d_v v, I w' = M - d_w w
    np.testing.assert_allclose(dx[3:], [(7.0 - 2.0 * 1.3) / 10.0,
                                        (-0.8 + 0.1 * 0.4) / 0.5], rtol=1e-14)


def test_wrench_torques_inverts_force_and_moment():
    R, b = 0.12, 0.45
    tau = wrench_torques(R, b).output(0.0, [], [3.0, 0.7])
    np.testing.assert_allclose([(tau[0] + tau[1]) / R,
                                b * (tau[0] - tau[1]) / (2 * R)], [3.0, 0.7],
                               rtol=1e-14)


def test_initial_gains_match_the_nominal_robot():
    # K1* = diag(m wc - d_v, I wc - d_w), K2* = wc diag(m, I) by hand.
    loop = velocity_loop(NOMINAL)
    x0 = dict(zip(loop.state_labels, initial_state(loop)))
    wc = 20.0
    want = {"K1[0,0]": 10 * wc - 2.0, "K1[1,1]": 0.5 * wc - 0.1,
            "K1[0,1]": 0.0, "K1[1,0]": 0.0, "K2[0,0]": 10 * wc,
            "K2[1,1]": 0.5 * wc, "K2[0,1]": 0.0, "K2[1,0]": 0.0}
    for label, value in want.items():
        assert x0[f"velocity_mrac_law_{label}"] == pytest.approx(value,
                                                                 abs=1e-12)


def test_nominal_robot_follows_the_first_order_model_and_gains_rest():
    # Matched from the start and z(0) = z_m(0): e = 0 for all t, so the
    # gains never move and v = c (1 - exp(-wc t)) for a step command c.
    loop = velocity_loop(NOMINAL)
    t = np.linspace(0.0, 1.0, 201)
    U = np.vstack([np.full_like(t, 1.5), np.full_like(t, -0.4)])
    r = run(loop, t, U)
    lag = 1.0 - np.exp(-20.0 * t)
    np.testing.assert_allclose(r.outputs[0], 1.5 * lag, atol=1e-8)
    np.testing.assert_allclose(r.outputs[1], -0.4 * lag, atol=1e-8)
    gains = [s for s in r.state_labels if "_K" in s]
    np.testing.assert_allclose(states(r, *gains)[:, -1],
                               states(r, *gains)[:, 0], atol=1e-8)


def lyapunov(r, true, gamma, wc=20.0):
    """V = e'Pe + tr(dTheta' Bn' B dTheta) / gamma, derived by hand.

    With e = z - z_m, the true B = Bn Lambda, the law Theta' = s phi'
    Gamma, s = Bn^-1 P e and Gamma = gamma I, V' = -e'Qe (Q = I).
    """
    P = np.eye(2) / (2 * wc)
    m, inertia = true.mass, true.inertia
    m_n, I_n = NOMINAL.mass, NOMINAL.inertia
    z = states(r, "dynamic_u_a_true", "dynamic_r_a_true")
    zm = states(r, "velocity_mrac_refmodel_v_m", "velocity_mrac_refmodel_w_m")
    e = z - zm
    K1 = states(r, *(f"velocity_mrac_law_K1[{j},{i}]" for j in range(2)
                     for i in range(2))).reshape(2, 2, -1)
    K2 = states(r, *(f"velocity_mrac_law_K2[{j},{i}]" for j in range(2)
                     for i in range(2))).reshape(2, 2, -1)
    K1s = np.diag([m * wc - true.friction_v, inertia * wc - true.friction_w])
    K2s = wc * np.diag([m, inertia])
    weight = np.array([1 / (m_n * m), 1 / (I_n * inertia)])  # Bn' B
    dK = np.concatenate([K1 - K1s[..., None], K2 - K2s[..., None]], axis=1)
    V = (np.einsum("it,ij,jt->t", e, P, e)
         + np.einsum("j,jkt->t", weight, dK ** 2) / gamma)
    return V, np.sum(e ** 2, axis=0)


def test_lyapunov_function_decreases_by_the_error_integral():
    # A heavier robot with other friction: V(T) - V(0) = -int e'e dt.
    true = twr.DynamicOptions(mass=30.0, inertia=1.2, friction_v=5.0,
                              friction_w=0.3)
    gamma = 1000.0
    loop = velocity_loop(true, gamma=gamma)
    t = np.linspace(0.0, 6.0, 6001)
    U = np.vstack([1 + 0.5 * np.sin(3 * t), 0.2 + 0.4 * np.sin(5 * t)])
    r = run(loop, t, U)
    V, ee = lyapunov(r, true, gamma)
    assert np.all(np.diff(V) <= 1e-9 * V[0])
    loss = np.concatenate([[0.0], np.cumsum(np.diff(t) * 0.5
                                            * (ee[1:] + ee[:-1]))])
    np.testing.assert_allclose(V[0] - V, loss, atol=1e-6 * V[0])
    assert loss[-1] > 0.05 * V[0]      # the identity is not 0 = 0


def test_two_laws_in_one_diagram_need_their_own_parameter_names():
    # python-control hands every block the union of the blocks' params:
    # two laws both called law_gain collide; with_param_prefix keeps each.
    B, P = np.array([[0.0], [1.0]]), np.eye(2)
    a = adaptive_law(B, P, name="a", inputs=["x[0]", "x[1]", "xm[0]",
                                             "xm[1]", "r[0]"],
                     outputs=["ua"], K2_0=[[1.0]])
    b = adaptive_law(2 * B, P, name="b", inputs=["x[0]", "x[1]", "xm[0]",
                                                 "xm[1]", "r[0]"],
                     outputs=["ub"], K2_0=[[1.0]])
    x = np.array([0.3, -0.2, 0.1, 0.0, 0.5])

    def rates(law_a, law_b):
        sys = ct.interconnect([law_a, law_b], inputs=list(a.input_labels),
                              outputs=["ua", "ub"])
        return sys.dynamics(0.0, np.r_[initial_state(a), initial_state(b)], x)

    alone = np.r_[a.dynamics(0.0, initial_state(a), x),
                  b.dynamics(0.0, initial_state(b), x)]
    assert not np.allclose(rates(a, b), alone)      # the collision
    np.testing.assert_allclose(
        rates(with_param_prefix(a, "a_"), with_param_prefix(b, "b_")), alone,
        rtol=1e-14)


def test_generated_rhs_of_the_nested_adaptive_cascade(rng):
    sc = twr.paper_scenario()
    blocks = twr.controller_blocks("kanayama", sc)
    robot = twr.dynamic_robot_a(twr.DynamicOptions(
        friction_v=1.0, payload=((2.0, 20.0, 1.0),)), inner="mrac",
        nominal=twr.DynamicOptions())
    loop = twr.tracking_loop(*blocks.blocks, robot_a=robot,
                             extra_outputs=DYNAMIC_OUTPUTS)
    from mrac_control.engine.codegen import LoopCode
    code = LoopCode(loop)
    theta = code.theta({}, 50.0)
    module = code.module(False)
    for t in (0.5, 3.0):
        z = rng.normal(size=loop.nstates)
        assert_step_matches(module, theta, loop, t, z, np.array([2.0, 0.5]))


def test_payload_step_breaks_the_pi_loop_not_the_adaptive_one():
    # Kanayama (fast outer loop) with a 3x payload at t = 10 s.
    sc = twr.paper_scenario().replace(horizon=30.0)
    nominal = twr.DynamicOptions()
    heavy = twr.DynamicOptions(payload=((10.0, 30.0, 1.5),))
    runs = [sc.replace(robot=twr.DynamicRobot(heavy, nominal, inner=inner))
            for inner in ("pi", "mrac")]
    batch = twr.batch.simulate_batch(runs, controller="kanayama",
                                     guards=mc.Guards(on_divergence="flag"))
    err = np.hypot(batch.signal("x_e"), batch.signal("y_e"))
    late = err[:, batch.time > 25.0].max(axis=1)
    assert not batch.diverged.any()
    # the PI loop, tuned for 10 kg, is unstable after the step: its error
    # grows; the adaptive one re-learns its gains and the error decays
    mid = err[:, (batch.time > 15.0) & (batch.time < 20.0)].max(axis=1)
    assert late[0] > 10 * mid[0]
    assert late[1] < mid[1] / 10
    assert late[1] < 1e-4


def test_fast_path_agrees_with_simulate_on_the_adaptive_cascade():
    # A heavier robot than the design (with a payload step, whose kink in
    # time limits both solvers' step control, the paths agree to 1e-5).
    sc = twr.paper_scenario().replace(horizon=12.0, robot=twr.DynamicRobot(
        twr.DynamicOptions(mass=30.0, inertia=1.5, friction_v=1.0),
        twr.DynamicOptions(), inner="mrac"))
    want = twr.simulate(sc, controller="kanayama", rtol=1e-10, atol=1e-12)
    got = twr.batch.simulate_batch([sc], controller="kanayama", rtol=1e-10,
                              atol=1e-12)
    for label in ("x_e", "y_e", "psi_e", "tau_R_applied", "w_L"):
        np.testing.assert_allclose(
            got.signal(label)[0],
            want.outputs[list(want.output_labels).index(label)], atol=1e-6)


def test_nested_initial_state_starts_the_inner_law_at_its_gains():
    robot = twr.DynamicRobot(inner="mrac").block()
    x0 = dict(zip(robot.state_labels, initial_state(robot)))
    assert x0["velocity_mrac_law_K2[0,0]"] == pytest.approx(200.0)
    sc = twr.paper_scenario().replace(robot=twr.DynamicRobot(inner="mrac"))
    loop, z0 = twr.build_loop(sc, "lqr")
    z0 = dict(zip(loop.state_labels, z0))
    assert z0["robot_a_velocity_mrac_law_K2[1,1]"] == pytest.approx(10.0)
    assert z0["robot_a_dynamic_x_a_true"] == sc.posture_a[0]


def test_with_param_prefix_refuses_what_it_cannot_rename():
    with pytest.raises(TypeError, match="^sys"):
        with_param_prefix(ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]), "p_")
    law = adaptive_law(np.eye(2), np.eye(2))
    with pytest.raises(ValueError, match="^prefix"):
        with_param_prefix(law, "")


@pytest.mark.parametrize("kwargs, exc, name", [
    ({"inner": "pid"}, ValueError, "inner"),
    ({"inner": "pi", "gamma": 5.0}, ValueError, "gamma"),
    ({"inner": "mrac", "gamma": -1.0}, ValueError, "gamma"),
    ({"bandwidth": 0.0}, ValueError, "bandwidth"),
    ({"options": "heavy"}, TypeError, "options"),
    ({"nominal": 3}, TypeError, "nominal")])
def test_bad_input_names_the_argument(kwargs, exc, name):
    with pytest.raises(exc, match=f"^{name}"):
        twr.DynamicRobot(**kwargs)
    with pytest.raises(exc, match=f"^{name}"):
        twr.dynamic_robot_a(**kwargs)
