"""The adaptive law (eqs. 22, 39, 41) and the generic MRAC loop."""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control.blocks.gain_packing import unpack_gains


def law_derivative_by_formula(B, P, x, xm, r, gx, gr):
    """Eqs. 39 and 41 with learning rates, written out independently."""
    e = x - xm
    left = np.linalg.inv(B.T @ B) @ B.T @ P @ e
    K1dot = np.outer(left, x) @ gx
    K2dot = -np.outer(left, r) @ gr
    return K1dot, K2dot


@pytest.mark.parametrize("n, m, p", [(3, 2, 3), (2, 1, 1), (4, 2, 1)])
def test_law_derivative_and_output_match_the_formula(rng, n, m, p):
    B = rng.normal(size=(n, m))
    M = rng.normal(size=(n, n))
    P = M @ M.T + np.eye(n)
    G = rng.normal(size=(n, n))
    gx = G @ G.T + np.eye(n)
    gr = 0.3
    law = mc.adaptive_law(B, P, K2_0=np.zeros((m, p)), gamma_x=gx, gamma_r=gr)
    for _ in range(5):
        K1, K2 = rng.normal(size=(m, n)), rng.normal(size=(m, p))
        x, xm, r = rng.normal(size=n), rng.normal(size=n), rng.normal(size=p)
        gains = np.concatenate([K1.ravel(), K2.ravel()])
        signals = np.concatenate([x, xm, r])
        K1dot, K2dot = law_derivative_by_formula(B, P, x, xm, r, gx, gr * np.eye(p))
        np.testing.assert_allclose(law.dynamics(0.0, gains, signals),
                                   np.concatenate([K1dot.ravel(), K2dot.ravel()]),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(law.output(0.0, gains, signals),
                                   -K1 @ x + K2 @ r, rtol=1e-12, atol=1e-12)


def test_law_signal_names_and_default_gains():
    B = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    law = mc.adaptive_law(B, np.eye(3))
    assert law.name == "mrac"
    assert law.input_labels == ["x[0]", "x[1]", "x[2]", "xm[0]", "xm[1]",
                                "xm[2]", "r[0]", "r[1]", "r[2]"]
    assert law.output_labels == ["u[0]", "u[1]"]
    assert law.state_labels[:3] == ["K1[0,0]", "K1[0,1]", "K1[0,2]"]
    assert law.state_labels[6:9] == ["K2[0,0]", "K2[0,1]", "K2[0,2]"]
    K1, K2 = unpack_gains(mc.initial_state(law), 2, 3, 3)
    np.testing.assert_array_equal(K1, np.eye(2, 3))
    np.testing.assert_array_equal(K2, np.eye(2, 3))


def test_paper_law_is_the_unit_learning_rate_case(rng):
    B = rng.normal(size=(3, 2))
    P = np.diag([5.0, 2.5, 0.1])
    plain, scaled = mc.adaptive_law(B, P), mc.adaptive_law(B, P, gamma_x=1.0, gamma_r=np.eye(3))
    z, s = rng.normal(size=12), rng.normal(size=9)
    np.testing.assert_array_equal(plain.dynamics(0, z, s), scaled.dynamics(0, z, s))


@pytest.mark.parametrize("kwargs, exc, message", [
    (dict(B=np.array([[1.0, 2.0], [2.0, 4.0], [0.0, 0.0]])), ValueError, "B: must have full column rank"),
    (dict(P=np.diag([1.0, -1.0, 1.0])), ValueError, "P: must be positive definite"),
    (dict(P=np.eye(2)), ValueError, "P: expected shape 3x3"),
    (dict(K1_0=np.eye(3)), ValueError, "K1_0: expected shape 2x3"),
    (dict(K2_0=np.ones((3, 3))), ValueError, r"K2_0: expected shape 2x\?"),
    (dict(K1_0=np.full((2, 3), np.nan)), ValueError, "K1_0: has non-finite"),
    (dict(gamma_x=-1.0), ValueError, "gamma_x: must be > 0"),
    (dict(gamma_r=np.ones((3, 3))), ValueError, "gamma_r: must be positive definite"),
    (dict(gamma_x="fast"), TypeError, "gamma_x"),
])
def test_law_rejects_bad_input(kwargs, exc, message):
    args = dict(B=np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]), P=np.eye(3))
    args.update(kwargs)
    B, P = args.pop("B"), args.pop("P")
    with pytest.raises(exc, match=message):
        mc.adaptive_law(B, P, **args)


def matched_example():
    """An unstable plant and a reference model matched by K*, L*."""
    A = np.array([[0.0, 1.0], [2.0, -1.0]])
    B = np.array([[0.0], [1.0]])
    K_star = np.array([[6.0, 3.0]])      # A - B K* has poles -2, -2
    L_star = np.array([[4.0]])
    Am, Bm = A - B @ K_star, B @ L_star
    return A, B, Am, Bm, K_star, L_star


def test_interconnect_connects_plant_refmodel_and_law_by_name(rng):
    A, B, Am, Bm, _, _ = matched_example()
    plant = ct.ss(A, B, np.eye(2), 0, inputs=["u[0]"], outputs=["x[0]", "x[1]"],
                  states=["x[0]", "x[1]"], name="plant")
    refmodel = mc.reference_model(Am, Bm)
    Q = np.eye(2)
    P = mc.lyapunov_matrix(Am, Q)
    law = mc.adaptive_law(B, P, K2_0=np.zeros((1, 1)))
    loop = ct.interconnect([plant, refmodel, law], inputs=["r[0]"],
                           outputs=["x[0]", "x[1]", "xm[0]", "xm[1]", "u[0]"])
    # Right-hand side of the same loop, by hand.
    for _ in range(3):
        z = rng.normal(size=loop.nstates)
        r = rng.normal(size=1)
        x, xm, K1, K2 = z[:2], z[2:4], z[4:6].reshape(1, 2), z[6:].reshape(1, 1)
        u = -K1 @ x + K2 @ r
        e = x - xm
        K1dot = (B.T @ P @ e)[:, None] * x[None, :] / (B.T @ B)
        K2dot = -(B.T @ P @ e)[:, None] * r[None, :] / (B.T @ B)
        expected = np.concatenate([A @ x + B @ u, Am @ xm + Bm @ r,
                                   K1dot.ravel(), K2dot.ravel()])
        np.testing.assert_allclose(loop.dynamics(0, z, r), expected, rtol=1e-12, atol=1e-12)


def test_create_mrac_iosystem_returns_law_and_loop():
    A, B, Am, Bm, _, _ = matched_example()
    plant = ct.ss(A, B, np.eye(2), 0, inputs=["u[0]"], outputs=["x[0]", "x[1]"],
                  name="plant")
    law, loop = mc.create_mrac_iosystem(plant, mc.reference_model(Am, Bm), np.eye(2))
    assert law.name == "mrac" and law.nstates == 3
    assert loop.input_labels == ["r[0]"]
    assert loop.output_labels == ["x[0]", "x[1]", "xm[0]", "xm[1]", "u[0]"]
    assert "mrac_K1[0,1]" in loop.state_labels
    K1, K2 = unpack_gains(mc.initial_state(law), 1, 2, 1)
    np.testing.assert_array_equal(K1, np.eye(1, 2))
    np.testing.assert_array_equal(K2, np.eye(1, 1))


def test_create_mrac_iosystem_rejects_misnamed_plant():
    A, B, Am, Bm, _, _ = matched_example()
    plant = ct.ss(A, B, np.eye(2), 0, inputs=["v"], outputs=["x[0]", "x[1]"])
    with pytest.raises(ValueError, match=r"plant: inputs must be \['u\[0\]'\]"):
        mc.create_mrac_iosystem(plant, mc.reference_model(Am, Bm))
    plant = ct.ss(A, B, np.eye(2), 0, inputs=["u[0]"], outputs=["y0", "y1"])
    with pytest.raises(ValueError, match="plant: outputs must be"):
        mc.create_mrac_iosystem(plant, mc.reference_model(Am, Bm))
    with pytest.raises(TypeError, match="plant"):
        mc.create_mrac_iosystem("plant", mc.reference_model(Am, Bm))


def test_matched_mrac_tracks_and_lyapunov_function_does_not_increase():
    A, B, Am, Bm, K_star, L_star = matched_example()
    plant = ct.ss(A, B, np.eye(2), 0, inputs=["u[0]"], outputs=["x[0]", "x[1]"],
                  name="plant")
    Q = np.diag([10.0, 20.0])
    gx, gr = np.diag([20.0, 10.0]), 10.0
    law, loop = mc.create_mrac_iosystem(plant, mc.reference_model(Am, Bm), Q,
                                        K1_0=np.zeros((1, 2)), K2_0=np.zeros((1, 1)),
                                        gamma_x=gx, gamma_r=gr)
    t = np.linspace(0, 30, 3001)
    r = np.sin(0.5 * t) + 0.5 * np.sin(1.3 * t)
    x0 = mc.initial_state(loop, {"plant": [1.0, -0.5]})
    resp = ct.input_output_response(loop, t, r, x0, solve_ivp_method="RK45",
                                    solve_ivp_kwargs=dict(rtol=1e-8, atol=1e-10))
    e = resp.outputs[:2] - resp.outputs[2:4]
    assert np.abs(e[:, -500:]).max() < 0.1 * np.abs(e[:, :500]).max()
    P = mc.lyapunov_matrix(Am, Q)
    V = mc.lyapunov_function(resp, B, P, K_star, L_star, gamma_x=gx, gamma_r=gr)
    assert V[0] > 10.0
    assert np.all(np.diff(V) <= 1e-6 * V[0])
    # dV/dt = -e^T Q e: the drop of V equals the integral of e^T Q e.
    from scipy.integrate import trapezoid
    eQe = np.einsum("it,ij,jt->t", e, Q, e)
    np.testing.assert_allclose(V[0] - V[-1], trapezoid(eQe, t), rtol=1e-3)


def test_a_non_hurwitz_reference_model_is_refused_naming_am():
    # issue 30, item 7: Am = [[0, 1], [1, -1]] has eigenvalues
    # (-1 +- sqrt(5)) / 2, one of them 0.618 > 0; it used to pass the
    # matching check with a warning about row 1
    B = np.array([[0.0], [1.0]])
    Am = np.array([[0.0, 1.0], [1.0, -1.0]])
    with pytest.raises(ValueError, match=r"^Am: not Hurwitz; eigenvalues with "
                                         r"non-negative real part: 0\.618"):
        mc.adaptive_law(B, np.eye(2), A=np.zeros((2, 2)), Am=Am, Bm=B)


@pytest.mark.parametrize("clip", [(0.0, 0.0), (-1.0, 0.0), (0.5, -0.25),
                                  (1.0, 1.0)])
def test_outward_adaptation_holds_only_the_rows_pushing_out(rng, clip):
    # Row j of (K1, K2) moves u_j = -K1 x + K2 r by -s_j phi^T Gamma phi
    # with s = (B^T B)^-1 B^T P e, phi = (x, -r): against the sign of s_j.
    # Where clip_j (the signed fraction by which u_j is clipped) has the
    # sign of that move, row j adapts at 1 - |clip_j|; else at full rate.
    B = rng.normal(size=(3, 2))
    M = rng.normal(size=(3, 3))
    P = M @ M.T + np.eye(3)
    law = mc.adaptive_law(B, P, K2_0=np.zeros((2, 3)), gamma_x=1.0,
                          gamma_r=1.0, adapt_input="outward")
    assert law.input_labels[-2:] == ["clip[0]", "clip[1]"]
    for _ in range(5):
        x, xm, r = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
        gains = rng.normal(size=12)
        K1dot, K2dot = law_derivative_by_formula(B, P, x, xm, r, np.eye(3),
                                                 np.eye(3))
        s = np.linalg.inv(B.T @ B) @ B.T @ P @ (x - xm)
        scale = np.where(s * np.asarray(clip) < 0, 1 - np.abs(clip), 1.0)
        expected = np.concatenate([(scale[:, None] * K1dot).ravel(),
                                   (scale[:, None] * K2dot).ravel()])
        np.testing.assert_allclose(
            law.dynamics(0.0, gains, np.concatenate([x, xm, r, clip])),
            expected, rtol=1e-12, atol=1e-12)
        # the move of u_j the rates make: never outward beyond 1 - |clip|
        move = -(K1dot @ x - K2dot @ r)
        assert np.all(np.sign(move) == -np.sign(s))


def test_the_adaptation_inputs_are_refused_when_not_a_bool_or_outward():
    with pytest.raises(TypeError, match="^adapt_input: expected a bool or "
                                        "'outward', got 'inward'"):
        mc.adaptive_law(np.eye(3)[:, :2], np.eye(3), adapt_input="inward")
