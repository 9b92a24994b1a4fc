"""Matching condition, MatchingWarning and matched reference models."""

import warnings

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control.twr import linearized_plant

# The paper's TWR model, typed from eq. 19 at u_b = 2, r_a = 0.5, and its
# reference model (Sec. 4).
A_TWR = np.array([[0.0, 0.5, 0.0], [-0.5, 0.0, 2.0], [0.0, 0.0, 0.0]])
B_TWR = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
AM_PAPER = np.diag([-10.0, -2.0, -50.0])
BM_PAPER = np.eye(3)
Q_PAPER = np.diag([100.0, 10.0, 10.0])


def test_ideal_gains_recovers_the_gains_that_built_a_matched_model():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(4, 4))
    B = rng.normal(size=(4, 2))
    K_star = rng.normal(size=(2, 4))
    L_star = rng.normal(size=(2, 3))
    res = mc.ideal_gains(A, B, A - B @ K_star, B @ L_star)
    np.testing.assert_allclose(res.K1, K_star, atol=1e-12)
    np.testing.assert_allclose(res.K2, L_star, atol=1e-12)
    np.testing.assert_allclose(res.residual_A, 0, atol=1e-12)
    np.testing.assert_allclose(res.residual_B, 0, atol=1e-12)
    assert res.matched and res.unmatched_rows == ()
    assert "hold" in res.message()


def test_paper_twr_model_cannot_match_in_row_2():
    res = mc.ideal_gains(A_TWR, B_TWR, AM_PAPER, BM_PAPER)
    # By hand: B^+ picks rows 1 and 3, so K1* holds rows 1 and 3 of
    # A - Am and row 2 of A - Am = (-0.5, 2, 2) is left over.
    np.testing.assert_allclose(res.K1, [[10.0, 0.5, 0.0], [0.0, 0.0, 50.0]])
    np.testing.assert_allclose(res.K2, [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(res.residual_A,
                               [[0, 0, 0], [-0.5, 2.0, 2.0], [0, 0, 0]],
                               atol=1e-12)
    np.testing.assert_allclose(res.residual_B, np.diag([0.0, -1.0, 0.0]),
                               atol=1e-12)
    assert not res.matched
    assert res.rows_A == (1,) and res.rows_B == (1,)
    assert res.unmatched_rows == (1,)
    msg = res.message()
    assert "row 2" in msg and "row 1" not in msg and "row 3" not in msg
    # The package's own linearised plant gives the same answer.
    plant = linearized_plant(2.0, 0.5)
    assert mc.ideal_gains(plant.A, plant.B, AM_PAPER,
                          BM_PAPER).unmatched_rows == (1,)


def test_least_squares_residual_for_a_non_selector_B():
    # B = (1, 1)^T, A - Am = I: B^+ = (1/2, 1/2), K1* = (1/2, 1/2),
    # residual I - B B^+ = [[1/2, -1/2], [-1/2, 1/2]]: both rows fail.
    res = mc.ideal_gains(np.zeros((2, 2)), [[1.0], [1.0]], -np.eye(2),
                         [[2.0], [2.0]])
    np.testing.assert_allclose(res.K1, [[0.5, 0.5]])
    np.testing.assert_allclose(res.residual_A, [[0.5, -0.5], [-0.5, 0.5]])
    np.testing.assert_allclose(res.K2, [[2.0]])
    assert res.rows_A == (0, 1) and res.rows_B == ()
    assert "row 1" in res.message() and "row 2" in res.message()


@pytest.mark.parametrize("args, name", [
    ((np.zeros((3, 2)), B_TWR, AM_PAPER, BM_PAPER), "A"),
    ((A_TWR, np.ones((2, 2)), AM_PAPER, BM_PAPER), "B"),
    ((A_TWR, B_TWR, np.eye(2), BM_PAPER), "Am"),
    ((A_TWR, B_TWR, AM_PAPER, np.eye(2)), "Bm"),
    ((np.full((3, 3), np.nan), B_TWR, AM_PAPER, BM_PAPER), "A"),
])
def test_ideal_gains_rejects_bad_input(args, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        mc.ideal_gains(*args)


def test_ideal_gains_rejects_negative_tolerance():
    with pytest.raises(ValueError, match="^tol:"):
        mc.ideal_gains(A_TWR, B_TWR, AM_PAPER, BM_PAPER, tol=-1.0)


def test_create_mrac_iosystem_warns_for_the_paper_model():
    plant = linearized_plant(2.0, 0.5)
    refmodel = mc.reference_model(AM_PAPER, BM_PAPER)
    with pytest.warns(mc.MatchingWarning, match="row 2") as record:
        mc.create_mrac_iosystem(plant, refmodel, Q_PAPER)
    # stacklevel points at the caller, not into the package.
    assert record[0].filename == __file__


def test_create_mrac_iosystem_is_silent_for_a_matched_model():
    plant = linearized_plant(2.0, 0.5)
    model = mc.matched_reference_model(plant, poles=[-1, -2, -3]).refmodel
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mc.create_mrac_iosystem(plant, model, Q_PAPER)


def test_adaptive_law_warns_only_when_given_an_unmatched_model():
    P = mc.lyapunov_matrix(AM_PAPER, Q_PAPER)
    with pytest.warns(mc.MatchingWarning, match="row 2") as record:
        mc.adaptive_law(B_TWR, P, A=A_TWR, Am=AM_PAPER, Bm=BM_PAPER)
    assert record[0].filename == __file__
    # row 2 of A - B K is A's row 2: matched by construction; K places
    # the poles at -1, -2, -3 (a reference model must be Hurwitz)
    K = ct.place(A_TWR, B_TWR, [-1.0, -2.0, -3.0])
    Am = A_TWR - B_TWR @ K
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mc.adaptive_law(B_TWR, P, A=A_TWR, Am=Am, Bm=B_TWR)
        mc.adaptive_law(B_TWR, P)  # no model given: nothing to check


def test_adaptive_law_wants_all_three_matrices():
    P = mc.lyapunov_matrix(AM_PAPER, Q_PAPER)
    with pytest.raises(ValueError, match="^A, Am, Bm:"):
        mc.adaptive_law(B_TWR, P, A=A_TWR)


@pytest.mark.parametrize("poles", [[-10, -2, -50], [-1, -1 + 2j, -1 - 2j]])
def test_matched_reference_model_place_has_the_requested_poles(poles):
    plant = linearized_plant(2.0, 0.5)
    model, K, L = mc.matched_reference_model(plant, "place", poles=poles)
    got = np.sort_complex(np.round(np.linalg.eigvals(model.A), 8))
    want = np.sort_complex(np.asarray(poles, complex))
    np.testing.assert_allclose(got, want, atol=1e-8)
    np.testing.assert_allclose(model.A, A_TWR - B_TWR @ K, atol=1e-12)
    np.testing.assert_allclose(model.B, B_TWR @ np.eye(2))
    np.testing.assert_allclose(L, np.eye(2))
    assert mc.ideal_gains(A_TWR, B_TWR, model.A, model.B).matched
    # Row 2 cannot be changed by K: it is the plant's own row 2.
    np.testing.assert_allclose(model.A[1], A_TWR[1])


def test_matched_reference_model_lqr_equals_A_minus_B_K_lqr():
    plant = linearized_plant(2.0, 0.5)
    Qw, R = np.diag([10.0, 5.0, 1.0]), np.diag([1.0, 0.5])
    K_lqr, _, _ = ct.lqr(A_TWR, B_TWR, Qw, R)
    L = np.array([[2.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    model, K, L_out = mc.matched_reference_model(plant, "lqr", Q=Qw, R=R,
                                                 L=L, name="lqr_model")
    np.testing.assert_allclose(K, K_lqr, rtol=1e-10)
    np.testing.assert_allclose(model.A, A_TWR - B_TWR @ K_lqr, atol=1e-10)
    np.testing.assert_allclose(model.B, B_TWR @ L)
    assert model.name == "lqr_model"
    assert list(model.input_labels) == ["r[0]", "r[1]", "r[2]"]
    res = mc.ideal_gains(A_TWR, B_TWR, model.A, model.B)
    np.testing.assert_allclose(res.K1, K_lqr, atol=1e-9)
    np.testing.assert_allclose(res.K2, L, atol=1e-12)


def test_matched_reference_model_lqr_default_weights_are_identity():
    plant = linearized_plant(2.0, 0.5)
    K_lqr = ct.lqr(A_TWR, B_TWR, np.eye(3), np.eye(2))[0]
    np.testing.assert_allclose(
        mc.matched_reference_model(plant, "lqr").K, K_lqr, rtol=1e-10)


@pytest.mark.parametrize("kwargs, exc, name", [
    (dict(method="place"), ValueError, "poles"),
    (dict(method="place", poles=[-1, -2]), ValueError, "poles"),
    (dict(method="place", poles=[-1, -2, 0.5]), ValueError, "poles"),
    (dict(method="place", poles=[-1, -2, np.nan]), ValueError, "poles"),
    (dict(method="lqr", Q=np.eye(2)), ValueError, "Q"),
    (dict(method="lqr", R=np.eye(3)), ValueError, "R"),
    (dict(method="lqr", L=np.eye(3)), ValueError, "L"),
    (dict(method="lqr", poles=[-1, -2, -3]), ValueError, "poles"),
    (dict(method="bogus"), ValueError, "method"),
])
def test_matched_reference_model_rejects_bad_input(kwargs, exc, name):
    plant = linearized_plant(2.0, 0.5)
    with pytest.raises(exc, match=f"^{name}:"):
        mc.matched_reference_model(plant, **kwargs)


def test_matched_reference_model_wants_a_state_space_plant():
    with pytest.raises(TypeError, match="^plant:"):
        mc.matched_reference_model(A_TWR, poles=[-1, -2, -3])


def _lyapunov_along(refmodel, K1_star, K2_star, r, horizon):
    """Simulate MRAC on the linearised plant and return t, V, e^T Q e."""
    plant = linearized_plant(2.0, 0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mc.MatchingWarning)
        law, loop = mc.create_mrac_iosystem(plant, refmodel, Q_PAPER)
    x0 = mc.initial_state(loop, {plant.name: [-1.0, 0.2, -np.pi / 2],
                                 law.name: mc.initial_state(law)})
    t = np.linspace(0.0, horizon, 401)
    resp = ct.input_output_response(
        loop, t, np.outer(r, np.ones_like(t)), x0,
        solve_ivp_kwargs=dict(rtol=1e-10, atol=1e-12))
    P = mc.lyapunov_matrix(refmodel.A, Q_PAPER)
    V = mc.lyapunov_function(resp, plant.B, P, K1_star, K2_star)
    e = resp.outputs[:3] - resp.outputs[3:6]
    return t, V, np.einsum("it,ij,jt->t", e, Q_PAPER, e)


def test_lyapunov_function_is_non_increasing_for_a_matched_model():
    plant = linearized_plant(2.0, 0.5)
    model, K, L = mc.matched_reference_model(plant, poles=[-1, -2, -3])
    # r is not zero, so K2 adapts and its term of V counts too.
    t, V, eQe = _lyapunov_along(model, K, L, [0.3, -0.2], horizon=1.0)
    assert np.all(np.diff(V) <= 1e-8 * V[0])
    assert V[-1] < 0.7 * V[0]
    # The theorem: dV/dt = -e^T Q e exactly when the model is matched.
    dV = np.gradient(V, t, edge_order=2)
    np.testing.assert_allclose(dV, -eQe, atol=1e-2 * eQe.max())


def test_lyapunov_function_can_rise_for_the_paper_model():
    # Without matching the proof fails, and V does rise: the check above
    # is not one that any response passes.
    ideal = mc.ideal_gains(A_TWR, B_TWR, AM_PAPER, BM_PAPER)
    model = mc.reference_model(AM_PAPER, BM_PAPER)
    t, V, eQe = _lyapunov_along(model, ideal.K1, ideal.K2, np.zeros(3), horizon=2.0)
    rise = V - np.minimum.accumulate(V)  # V above its running minimum
    assert rise.max() > 1e-4 * V[0]  # far above the solver's 1e-10
    dV = np.gradient(V, t, edge_order=2)
    assert np.abs(dV + eQe).max() > 0.1 * eQe.max()
