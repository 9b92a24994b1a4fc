"""Indirect MRAC: the multi-input projection, its boundary, the defaults.

Values against hand computations: the projection on the set
lambda_min(sym(B_0' B_hat)) >= b_min for two inputs (not only the
scalar case, where several wrong rules coincide), the point exactly on
the bound, and the documented defaults (b_min, gamma_A, gamma_B, Q).
"""

import numpy as np
import pytest

from mrac_control import lyapunov_matrix, initial_state
from mrac_control.blocks.indirect import indirect_adaptive_law, indirect_gains

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")

AM = np.array([[-2.0, 0.5, 0.0], [0.0, -1.5, 0.3], [0.2, 0.0, -3.0]])
BM = np.array([[1.0, 0.0], [0.0, 2.0], [0.5, 0.5]])
# orthonormal columns, not along the axes
_Q, _ = np.linalg.qr(np.array([[1.0, 2.0], [0.5, -1.0], [2.0, 0.3]]))
B0 = _Q


def _rotation(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def _free_update(P, Ah, Bh, xh, x, r, gamma_B=1.0):
    """gamma_B P eps u' with u the certainty-equivalence control."""
    pinv = np.linalg.pinv(Bh)
    u = -pinv @ (Ah - AM) @ x + pinv @ BM @ r
    return gamma_B * P @ np.outer(x - xh, u)


def _on_bound(b_min, angle=0.7):
    """B_hat = B0 M with sym(B0' B_hat) = M of eigenvalues (b_min, 2)."""
    R = _rotation(angle)
    M = R @ np.diag([b_min, 2.0]) @ R.T
    return B0 @ M, R[:, 0]          # R[:, 0]: the eigenvector of b_min


def test_two_input_projection_removes_exactly_the_outward_part():
    b_min = 0.3
    law = indirect_adaptive_law(AM, BM, A_0=np.zeros((3, 3)), B_0=B0,
                                b_min=b_min)
    P = lyapunov_matrix(AM, np.eye(3))
    Bh, v = _on_bound(b_min)
    assert np.linalg.eigvalsh(0.5 * (B0.T @ Bh + Bh.T @ B0))[0] == \
        pytest.approx(b_min, abs=1e-14)
    Ah = np.array([[0.1, 0.2, 0.0], [0.0, -0.3, 0.1], [0.4, 0.0, 0.2]])
    x, r = np.array([1.0, -0.5, 0.3]), np.array([0.7, -1.1])
    grad = B0 @ np.outer(v, v)         # d lambda_min / d B_hat
    for xh in (np.array([0.2, 0.4, -0.1]), np.array([1.8, -1.4, 0.7])):
        free = _free_update(P, Ah, Bh, xh, x, r)
        z = np.concatenate([Ah.ravel(), Bh.ravel(), xh])
        Bdot = law.dynamics(0, z, np.concatenate([x, r]))[9:15].reshape(3, 2)
        rate = np.sum(free * grad)     # d lambda_min / dt of the free update
        if rate >= 0:                  # inward or tangent: left alone
            np.testing.assert_allclose(Bdot, free, rtol=1e-10, atol=1e-13)
        else:                          # outward: the normal part removed
            expected = free - rate / np.sum(grad * grad) * grad
            np.testing.assert_allclose(Bdot, expected, rtol=1e-10, atol=1e-13)
            assert np.sum(Bdot * grad) == pytest.approx(0.0, abs=1e-12)
    # both cases were met (the two xhat give opposite eps directions)
    rates = [np.sum(_free_update(P, Ah, Bh, xh, x, r) * grad)
             for xh in (np.array([0.2, 0.4, -0.1]), np.array([1.8, -1.4, 0.7]))]
    assert min(rates) < 0 < max(rates)


def test_projection_acts_on_the_bound_itself_and_not_inside():
    # scalar input, B_hat exactly b_min: an outward update is stopped (the
    # rule is "w <= b_min", the boundary included); just inside it is not
    law = indirect_adaptive_law([[-1.0]], [[1.0]], A_0=[[0.0]], B_0=[[1.0]],
                                b_min=0.25)
    x, r = 1.0, 2.0
    for bh, stopped in ((0.25, True), (0.25 * (1 + 1e-9), False)):
        z = np.array([0.3, bh, 2.0])       # eps = -1 < 0, u > 0: outward
        u = -(0.3 + 1.0) / bh * x + 1.0 / bh * r
        free = 0.5 * (x - 2.0) * u
        assert free < 0
        got = law.dynamics(0, z, [x, r])[1]
        assert got == (pytest.approx(0.0, abs=1e-15) if stopped
                       else pytest.approx(free, rel=1e-12))


def test_documented_defaults():
    # b_min: a tenth of lambda_min(B_0' B_0); gamma_A = gamma_B = 1; Q = I
    B_0 = np.array([[2.0, 0.0], [0.0, 0.5], [0.0, 0.0]])
    law = indirect_adaptive_law(AM, BM, A_0=np.eye(3), B_0=B_0)
    assert law.params["b_min"] == pytest.approx(0.1 * 0.25)
    assert law.params["gamma_A"] == 1.0 and law.params["gamma_B"] == 1.0
    np.testing.assert_allclose(law.params["indirect_P"],
                               lyapunov_matrix(AM, np.eye(3)), rtol=1e-12)
    assert law.name == "indirect"
    assert law.output_labels == ["u[0]", "u[1]", "xhat[0]", "xhat[1]", "xhat[2]"]
    np.testing.assert_array_equal(initial_state(law), np.concatenate(
        [np.eye(3).ravel(), B_0.ravel(), np.zeros(3)]))


def test_b_min_equal_to_its_limit_is_refused():
    B_0 = np.array([[2.0], [0.0], [0.0]])
    with pytest.raises(ValueError, match="^b_min: must be below"):
        indirect_adaptive_law(AM, BM, A_0=np.eye(3), B_0=B_0, b_min=4.0)
    indirect_adaptive_law(AM, BM, A_0=np.eye(3), B_0=B_0, b_min=3.999)


def test_gains_solve_the_matching_equations_with_fewer_inputs_than_states():
    # m = 2 < n = 3: the least-squares solution, by the normal equations
    rng = np.random.default_rng(5)
    Ah, Bh = rng.normal(size=(3, 3)), rng.normal(size=(3, 2))
    K1, K2 = indirect_gains(Ah, Bh, AM, BM)
    np.testing.assert_allclose(K1, np.linalg.lstsq(Bh, Ah - AM, rcond=None)[0],
                               rtol=1e-10)
    np.testing.assert_allclose(K2, np.linalg.lstsq(Bh, BM, rcond=None)[0],
                               rtol=1e-10)
