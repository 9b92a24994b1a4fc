"""The MRAC variants and the integral-action baselines of the robot.

Checked against numbers derived by hand (the bias weight a constant slip
implies, the integrator state a constant disturbance implies, the poles
of Kanayama + integral on a straight line) and against python-control's
own LQI (`control.create_statefbk_iosystem` with integral action).
"""

import warnings

import control as ct
import numpy as np
import pytest

from mrac_control import twr
from mrac_control.engine.codegen import LoopCode
from mrac_control.twr.control.integral import (INTEGRATED, KANAYAMA_I_GAINS,
                                       kanayama_i_law, lqi_gains, lqi_law)
from mrac_control.twr.models.posture import error_dynamics
from _compiled import assert_step_matches

NEW = ["lqi", "kanayama_i", "mrac_bias", "mrac_feedforward", "mrac_matched",
       "mrac_matched_bias"]
PAPER = twr.paper_scenario()
TIGHT = {"rtol": 1e-9, "atol": 1e-12}


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Unused output", UserWarning)
        yield


def final_error(response):
    """|x_e|, |y_e|, |psi_e| at the last time point."""
    labels = list(response.output_labels)
    return np.array([abs(response.outputs[labels.index(k)][-1])
                     for k in ("x_e", "y_e", "psi_e")])


def final_state(response, label):
    return response.states[list(response.state_labels).index(label)][-1]


@pytest.mark.parametrize("slip", [0.5, (0.8, 1.3)])
def test_bias_weight_converges_to_the_value_the_slip_implies(slip):
    # At zero error robot A must truly move at (u_b, r_b): kappa u_a = u_b,
    # so u = (u_b - u_a, r_b - r_a) = (u_b (1 - 1/k_u), r_b (1 - 1/k_r))
    # and the law's -W^T * 1 equals it.
    k_u, k_r = np.broadcast_to(slip, 2)
    sc = PAPER.replace(robot=twr.RobotOptions(slip=slip))
    response = twr.simulate(sc, controller="mrac_matched_bias", **TIGHT)
    want_W = [2.0 * (1 / k_u - 1), 0.5 * (1 / k_r - 1)]
    got_W = [final_state(response, f"mrac_W[0,{j}]") for j in range(2)]
    np.testing.assert_allclose(got_W, want_W, rtol=1e-6)
    np.testing.assert_array_less(final_error(response), 1e-6)


def test_without_the_bias_the_slip_leaves_a_steady_error():
    sc = PAPER.replace(robot=twr.RobotOptions(slip=0.5))
    response = twr.simulate(sc, controller="mrac_matched", **TIGHT)
    assert np.hypot(*final_error(response)[:2]) > 0.01


def test_matched_mrac_starts_at_the_lqr_gain_and_stays_there_nominally():
    blocks = twr.controller_blocks("mrac_matched", PAPER)
    K = twr.lqr_law(2.0, 0.5).params["K"]
    np.testing.assert_allclose(blocks.initial_state["mrac"][:6], np.ravel(K))
    # Nominal robot, matched model, ideal gains, x_m(0) = x(0): x follows
    # x_m up to the linearisation error (second order in a 1 cm / 0.01
    # rad start), so the gains hardly move.
    sc = PAPER.replace(posture_a=(0.01, 2.01, 0.01))
    response = twr.simulate(sc.replace(xm0=sc.initial_error()),
                            controller="mrac_matched", horizon=5.0, **TIGHT)
    K1 = [final_state(response, f"mrac_K1[{j},{i}]")
          for j in range(2) for i in range(3)]
    np.testing.assert_allclose(K1, np.ravel(K), atol=1e-4)


def test_lqi_matches_create_statefbk_iosystem_on_the_linear_plant():
    plant = twr.linearized_plant(2.0, 0.5, inputs=["u[0]", "u[1]"],
                                 states=["x_e", "y_e", "psi_e"],
                                 outputs=["x_e", "y_e", "psi_e"], name="plant")
    K, Ki = lqi_gains(2.0, 0.5)
    reference = ct.create_statefbk_iosystem(plant, np.hstack([K, Ki]),
                                            integral_action=INTEGRATED)[1]
    ours = ct.interconnect([plant, lqi_law(2.0, 0.5)], inputs=[],
                           outputs=["x_e", "y_e", "psi_e"])
    T = np.linspace(0, 8, 401)
    x0 = [0.3, -0.4, 0.2]
    want = ct.input_output_response(reference, T, 0, x0 + [0, 0], **{
        "solve_ivp_kwargs": TIGHT})
    got = ct.input_output_response(ours, T, 0, x0 + [0, 0],
                                   solve_ivp_kwargs=TIGHT)
    np.testing.assert_allclose(got.outputs, want.outputs[:3], atol=1e-8)
    eig_ref = np.sort_complex(np.linalg.eigvals(reference.A))
    eig_ours = np.sort_complex(np.linalg.eigvals(
        ct.linearize(ours, np.zeros(5), []).A))
    np.testing.assert_allclose(eig_ours, eig_ref, atol=1e-9)


def test_lqi_removes_a_constant_input_disturbance():
    # x' = A x + B (u + d): at rest A x + B (u + d) = 0 and C x = 0 force
    # x = 0, u = -d, so -Ki z = -d: z = Ki^-1 d.
    A = np.asarray(twr.linearized_plant(2.0, 0.5).A)
    B = twr.twr_input_matrix()
    d = np.array([0.4, -0.2])
    plant = ct.ss(A, np.hstack([B, B]), np.eye(3), 0, name="plant",
                  inputs=["u[0]", "u[1]", "d[0]", "d[1]"],
                  states=["x_e", "y_e", "psi_e"],
                  outputs=["x_e", "y_e", "psi_e"])
    law = lqi_law(2.0, 0.5)
    loop = ct.interconnect([plant, law], inputs=["d[0]", "d[1]"],
                           outputs=["x_e", "y_e", "psi_e"])
    T = np.linspace(0, 40, 201)
    response = ct.input_output_response(loop, T, np.outer(d, np.ones_like(T)),
                                        np.zeros(5), solve_ivp_kwargs=TIGHT)
    np.testing.assert_allclose(response.outputs[:, -1], 0, atol=1e-7)
    Ki = law.params["lqi_Ki"]
    np.testing.assert_allclose(response.states[3:, -1],
                               np.linalg.solve(Ki, d), rtol=1e-6)


def test_kanayama_i_poles_on_a_straight_line():
    # x channel s^2 + Kx s + Kix; y channel, s = u_b sigma:
    # sigma^3 + Ktheta sigma^2 + Ky sigma + Kiy.
    u_b = 1.5
    g = {"Kx": 10.0, "Ky": 64.0, "Ktheta": 16.0, **KANAYAMA_I_GAINS}
    loop = ct.interconnect([error_dynamics(), twr.velocity_command(),
                            kanayama_i_law()], inputs=["u_b", "r_b"],
                           outputs=["x_e", "y_e", "psi_e"])
    lin = ct.linearize(loop, np.zeros(5), [u_b, 0.0])
    # Compare characteristic polynomials (the x channel's double root
    # at -Kx/2 is ill-conditioned as a root).
    y_channel = np.array([1, u_b * g["Ktheta"], u_b ** 2 * g["Ky"],
                          u_b ** 3 * g["Kiy"]])
    want = np.polymul([1, g["Kx"], g["Kix"]], y_channel)
    np.testing.assert_allclose(np.poly(lin.A), want, rtol=1e-6)


@pytest.mark.parametrize("name", ["lqi", "kanayama_i"])
def test_integral_baselines_remove_the_slip_error(name):
    sc = PAPER.replace(robot=twr.RobotOptions(slip=(0.5, 0.7)))
    response = twr.simulate(sc, controller=name, horizon=60.0, **TIGHT)
    np.testing.assert_array_less(final_error(response), 1e-6)


@pytest.mark.parametrize("name", NEW)
def test_generated_rhs_equals_the_loop_at_random_states(name, rng):
    sc = PAPER.replace(robot=twr.RobotOptions(slip=(0.7, 1.2)))
    loop, _ = twr.build_loop(sc, name)
    code = LoopCode(loop)
    theta = code.theta({}, 50.0)
    module = code.module(False)
    for _ in range(3):
        z = rng.normal(size=loop.nstates)
        u = np.concatenate([rng.uniform(0.5, 3, 1), rng.uniform(-1, 1, 1),
                            rng.normal(size=loop.ninputs - 2)])
        t = rng.uniform(0, 20)
        assert_step_matches(module, theta, loop, t, z, u)


def test_batch_runs_the_variants_from_one_design():
    runs = [PAPER.replace(robot=twr.RobotOptions(slip=s)) for s in (0.5, 0.8)]
    batch = twr.batch.simulate_batch(runs, horizon=30.0, controller="mrac_matched_bias")
    for i in range(len(runs)):
        np.testing.assert_array_less(final_error(batch.response(i)), 1e-5)


@pytest.mark.parametrize("call, name", [
    (lambda: twr.simulate(PAPER, controller="mrac_bogus"), "controller"),
    (lambda: kanayama_i_law(Kix=-1.0), "Kix"),
    (lambda: kanayama_i_law(Kiy=0.0), "Kiy"),
    (lambda: lqi_law(2.0, 0.5, Qi=np.eye(3)), "Qi"),
    (lambda: lqi_law(0.0, 0.0), "u_b"),
])
def test_bad_input_names_the_argument(call, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        call()
