"""The reference-model report against hand computations and theorems."""

import numpy as np
import pytest
import scipy.linalg

import mrac_control as mc
from mrac_control.twr import linearized_plant


def test_scalar_multiple_of_identity():
    # Am = -a I, Q = q I: P = q / (2a) I and alpha = q / (q / 2a) = 2a.
    a, q = 3.0, 6.0
    rep = mc.reference_model_report(-a * np.eye(3), q * np.eye(3))
    np.testing.assert_allclose(rep.P, q / (2 * a) * np.eye(3), atol=1e-12)
    np.testing.assert_allclose(rep.P_eigenvalues, [1.0, 1.0, 1.0])
    assert rep.decay_rate == pytest.approx(2 * a)
    assert rep.decay_rate_best == pytest.approx(2 * a)
    np.testing.assert_allclose(rep.poles, [-a] * 3)
    np.testing.assert_allclose(rep.wn, [a] * 3)
    np.testing.assert_allclose(rep.damping, [1.0] * 3)
    np.testing.assert_allclose(rep.time_constants, [1 / a] * 3)
    assert rep.condition_number == pytest.approx(1.0)


def test_paper_reference_model():
    # Diagonal Am, Q: p_i = q_i / (2 |lambda_i|) = (5, 2.5, 0.1);
    # alpha = min(q) / max(p) = 10 / 5 = 2; the best rate of this V is
    # min(q_i / p_i) = min(2 |lambda_i|) = 4.
    rep = mc.reference_model_report(
        mc.reference_model(np.diag([-10.0, -2, -50]), np.eye(3)),
        np.diag([100.0, 10, 10]))
    np.testing.assert_allclose(rep.P, np.diag([5.0, 2.5, 0.1]), atol=1e-12)
    np.testing.assert_allclose(rep.P_eigenvalues, [0.1, 2.5, 5.0])
    assert rep.decay_rate == pytest.approx(2.0)
    assert rep.decay_rate_best == pytest.approx(4.0)
    np.testing.assert_allclose(np.sort(rep.time_constants), [0.02, 0.1, 0.5])
    assert rep.matching is None


def test_second_order_underdamped():
    # Am = [[0, 1], [-k, -c]], k = wn^2 = 4, c = 2 zeta wn = 2: poles
    # -1 +- j sqrt(3), wn = 2, zeta = 0.5, tau = 1. With Q = I, by hand:
    # p12 = 1 / (2k), p22 = (p12 + 1/2) / c, p11 = c p12 + k p22.
    k, c = 4.0, 2.0
    p12 = 1 / (2 * k)
    p22 = (p12 + 0.5) / c
    p11 = c * p12 + k * p22
    P = np.array([[p11, p12], [p12, p22]])
    tr, det = p11 + p22, p11 * p22 - p12 ** 2
    lam_max = (tr + np.sqrt(tr ** 2 - 4 * det)) / 2
    rep = mc.reference_model_report([[0.0, 1.0], [-k, -c]])
    np.testing.assert_allclose(rep.P, P, atol=1e-12)
    assert rep.decay_rate == pytest.approx(1 / lam_max)
    np.testing.assert_allclose(np.sort_complex(rep.poles),
                               [-1 - 1j * np.sqrt(3), -1 + 1j * np.sqrt(3)])
    np.testing.assert_allclose(rep.wn, [2.0, 2.0])
    np.testing.assert_allclose(rep.damping, [0.5, 0.5])
    np.testing.assert_allclose(rep.time_constants, [1.0, 1.0])


def test_decay_bounds_hold_along_the_error_dynamics():
    # e(t) = expm(Am t) e0 solves e' = Am e; V = e^T P e must stay under
    # V(0) exp(-alpha t), and under V(0) exp(-best t) as well.
    Am = np.array([[-1.0, 4.0, 0.0], [0.0, -2.0, 1.0], [0.5, 0.0, -3.0]])
    Q = np.diag([2.0, 1.0, 5.0])
    rep = mc.reference_model_report(Am, Q)
    assert rep.decay_rate <= rep.decay_rate_best
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 4.0, 81)
    for e0 in rng.normal(size=(5, 3)):
        e = np.array([scipy.linalg.expm(Am * tk) @ e0 for tk in t]).T
        V = np.einsum("it,ij,jt->t", e, rep.P, e)
        assert np.all(V <= rep.V_bound(t, V[0]) * (1 + 1e-9))
        assert np.all(V <= V[0] * np.exp(-rep.decay_rate_best * t)
                      * (1 + 1e-9))
        norms = np.linalg.norm(e, axis=0)
        assert np.all(norms <= rep.error_bound(t, norms[0]) * (1 + 1e-9))


def test_bound_is_attained_for_a_multiple_of_identity():
    rep = mc.reference_model_report(-2.0 * np.eye(2), np.eye(2))
    e0 = np.array([1.0, -2.0])
    t = np.linspace(0, 2, 11)
    V = np.array([np.exp(-4 * tk) * e0 @ rep.P @ e0 for tk in t])
    np.testing.assert_allclose(V, rep.V_bound(t, V[0]), rtol=1e-12)


def test_matching_of_the_paper_model_is_reported():
    plant = linearized_plant(2.0, 0.5)
    rep = mc.reference_model_report(
        mc.reference_model(np.diag([-10.0, -2, -50]), np.eye(3)),
        np.diag([100.0, 10, 10]), plant=plant)
    assert rep.matching is not None and not rep.matching.matched
    assert rep.matching.unmatched_rows == (1,)
    assert "row 2" in str(rep) and "row 2" in rep._repr_markdown_()


def test_text_and_markdown_show_the_numbers():
    rep = mc.reference_model_report(np.diag([-10.0, -2, -50]),
                                    np.diag([100.0, 10, 10]))
    text = str(rep)
    for piece in ("-10", "-50", "alpha", "= 2 1/s", "eig(P) = 0.1, 2.5, 5"):
        assert piece in text
    md = rep._repr_markdown_()
    assert "| pole | wn [rad/s] | damping | tau [s] |" in md
    assert md.count("\n| -") == 3  # one table row per pole


def test_state_space_and_array_give_the_same_report():
    Am = np.array([[-1.0, 2.0], [0.0, -3.0]])
    a = mc.reference_model_report(Am)
    b = mc.reference_model_report(mc.reference_model(Am, np.eye(2)))
    np.testing.assert_allclose(a.P, b.P)
    assert a.decay_rate == b.decay_rate


@pytest.mark.parametrize("refmodel, Q, exc, name", [
    (np.diag([-1.0, 0.5]), None, ValueError, "refmodel"),
    (np.ones((2, 3)), None, ValueError, "refmodel"),
    (np.array([[-1.0, np.inf], [0, -1]]), None, ValueError, "refmodel"),
    (-np.eye(2), np.eye(3), ValueError, "Q"),
    (-np.eye(2), -np.eye(2), ValueError, "Q"),
    (-np.eye(2), [[1.0, 2.0], [0.0, 1.0]], ValueError, "Q"),
    (None, None, TypeError, "refmodel"),
])
def test_bad_input(refmodel, Q, exc, name):
    with pytest.raises(exc, match=f"^{name}:"):
        mc.reference_model_report(refmodel, Q)


def test_plant_arguments_are_checked():
    with pytest.raises(TypeError, match="^plant:"):
        mc.reference_model_report(
            mc.reference_model(-np.eye(3), np.eye(3)), plant=np.eye(3))
    with pytest.raises(TypeError, match="^refmodel:"):
        mc.reference_model_report(-np.eye(3),
                                  plant=linearized_plant(2.0, 0.5))
