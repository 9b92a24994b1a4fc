"""Reference model (eq. 21) and Lyapunov matrix (eq. 32)."""

import control as ct
import numpy as np
import pytest

import mrac_control as mc


def random_hurwitz(rng, n):
    """A random Hurwitz matrix: a random matrix shifted left of its spectrum."""
    M = rng.normal(size=(n, n))
    return M - (np.max(np.linalg.eigvals(M).real) + 0.5) * np.eye(n)


def random_spd(rng, n):
    M = rng.normal(size=(n, n))
    return M @ M.T + 0.1 * np.eye(n)


def test_reference_model_is_statespace_with_named_signals():
    Am = np.diag([-1.0, -2.0])
    Bm = np.array([[1.0], [2.0]])
    sys = mc.reference_model(Am, Bm)
    assert isinstance(sys, ct.StateSpace)
    assert sys.input_labels == ["r[0]"]
    assert sys.state_labels == ["xm[0]", "xm[1]"]
    assert sys.output_labels == ["xm[0]", "xm[1]"]
    np.testing.assert_array_equal(sys.C, np.eye(2))
    # Step response of decoupled first-order lags: xm_i -> b_i / |a_i|.
    np.testing.assert_allclose(ct.dcgain(sys).ravel(), [1.0, 1.0])


def test_reference_model_passes_keywords():
    sys = mc.reference_model(-np.eye(1), np.eye(1), name="ref", inputs=["w"])
    assert sys.name == "ref" and sys.input_labels == ["w"]


def test_lyapunov_matrix_solves_the_equation(rng):
    for n in (1, 2, 3, 5):
        Am, Q = random_hurwitz(rng, n), random_spd(rng, n)
        P = mc.lyapunov_matrix(Am, Q)
        np.testing.assert_allclose(Am.T @ P + P @ Am, -Q, atol=1e-9 * np.abs(Q).max())
        np.testing.assert_allclose(P, P.T)
        assert np.linalg.eigvalsh(P).min() > 0


def test_lyapunov_matrix_of_the_paper_by_hand():
    # Diagonal Am = diag(a) and Q = diag(q): 2 a_i p_i = -q_i.
    P = mc.lyapunov_matrix(np.diag([-10.0, -2.0, -50.0]), np.diag([100.0, 10.0, 10.0]))
    np.testing.assert_allclose(P, np.diag([5.0, 2.5, 0.1]), atol=1e-12)


def test_lyapunov_matrix_against_integral_definition(rng):
    # P = int_0^inf exp(Am^T t) Q exp(Am t) dt, by quadrature.
    from scipy.integrate import quad_vec
    from scipy.linalg import expm
    Am, Q = random_hurwitz(rng, 3), random_spd(rng, 3)
    P_int, _ = quad_vec(lambda t: expm(Am.T * t) @ Q @ expm(Am * t), 0, 200)
    np.testing.assert_allclose(mc.lyapunov_matrix(Am, Q), P_int, rtol=1e-6)


@pytest.mark.parametrize("Am, message", [
    (np.diag([-1.0, 0.5]), r"Am: not Hurwitz.*0\.5"),
    (np.array([[0.0, 1.0], [-1.0, 0.0]]), r"Am: not Hurwitz.*1j"),
    (np.ones((2, 3)), r"Am: must be square"),
    (np.array([[np.nan, 0.0], [0.0, -1.0]]), r"Am: has non-finite"),
])
def test_reference_model_rejects_bad_Am(Am, message):
    with pytest.raises(ValueError, match=message):
        mc.reference_model(Am, np.eye(2))


def test_reference_model_rejects_bad_Bm():
    with pytest.raises(ValueError, match=r"Bm: expected shape 2x\?"):
        mc.reference_model(-np.eye(2), np.eye(3))
    with pytest.raises(TypeError, match="Bm"):
        mc.reference_model(-np.eye(2), "identity")


@pytest.mark.parametrize("Q, message", [
    (np.array([[1.0, 0.5], [0.0, 1.0]]), "Q: must be symmetric"),
    (np.diag([1.0, -1.0]), "Q: must be positive definite"),
    (np.diag([1.0, 0.0]), "Q: must be positive definite"),
    (np.eye(3), "Q: expected shape 2x2"),
    (np.diag([1.0, np.inf]), "Q: has non-finite"),
])
def test_lyapunov_matrix_rejects_bad_Q(Q, message):
    with pytest.raises(ValueError, match=message):
        mc.lyapunov_matrix(-np.eye(2), Q)
