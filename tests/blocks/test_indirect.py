"""Indirect MRAC (issue 9, item 3): formula, convergence, matching."""

import numpy as np
import pytest

from mrac_control import lyapunov_matrix
from mrac_control.kernel.jit import NUMBA
from mrac_control.examples.benchmarks import (MSD_A, MSD_AM, MSD_B, MSD_BM,
                                              mass_spring_damper, satellite_spin)
from mrac_control.blocks.indirect import indirect_adaptive_law
from _compiled import assert_compiled_matches
from mrac_control import lyapunov_matrix, initial_state
from mrac_control.blocks.indirect import indirect_adaptive_law, indirect_gains

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")


def case(rng, n=3, m=2, p=2):
    M = rng.normal(size=(n, n))
    Am = -(M @ M.T + np.eye(n))
    Bm = rng.normal(size=(n, p))
    B0 = rng.normal(size=(n, m))
    return Am, Bm, B0


def by_formula(Am, Bm, P, Ah, Bh, xh, x, r, gA, gB):
    pinv = np.linalg.pinv(Bh)
    u = -pinv @ (Ah - Am) @ x + pinv @ Bm @ r
    eps = x - xh
    return (np.concatenate([(gA * P @ np.outer(eps, x)).ravel(),
                            (gB * P @ np.outer(eps, u)).ravel(),
                            Am @ (xh - x) + Ah @ x + Bh @ u]), u)


def test_derivative_and_output_match_the_formula(rng):
    Am, Bm, B0 = case(rng)
    Q = np.diag([1.0, 2.0, 3.0])
    law = indirect_adaptive_law(Am, Bm, A_0=np.zeros((3, 3)), B_0=B0, Q=Q,
                                gamma_A=2.0, gamma_B=0.5, b_min=1e-6)
    assert law.state_labels[:2] == ["A_hat[0,0]", "A_hat[0,1]"]
    assert law.state_labels[9:11] == ["B_hat[0,0]", "B_hat[0,1]"]
    assert law.state_labels[-3:] == ["xhat[0]", "xhat[1]", "xhat[2]"]
    assert law.input_labels == ["x[0]", "x[1]", "x[2]", "r[0]", "r[1]"]
    P = lyapunov_matrix(Am, Q)
    for _ in range(4):
        Ah, xh = rng.normal(size=(3, 3)), rng.normal(size=3)
        Bh = B0 + 0.1 * rng.normal(size=(3, 2))     # inside the set
        x, r = rng.normal(size=3), rng.normal(size=2)
        z = np.concatenate([Ah.ravel(), Bh.ravel(), xh])
        dot, u = by_formula(Am, Bm, P, Ah, Bh, xh, x, r, 2.0, 0.5)
        np.testing.assert_allclose(law.dynamics(0, z, np.concatenate([x, r])), dot, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(law.output(0, z, np.concatenate([x, r])),
                                   np.concatenate([u, xh]), rtol=1e-9, atol=1e-12)


def test_projection_stops_b_hat_at_the_bound():
    # Scalar input: lambda_min(sym(B0' Bh)) = b0 * bh. On the bound with
    # an update pushing bh lower, the B_hat derivative vanishes; pushing
    # it higher is left alone.
    Am, Bm = np.array([[-1.0]]), np.array([[1.0]])
    law = indirect_adaptive_law(Am, Bm, A_0=[[0.0]], B_0=[[1.0]], b_min=0.2)
    P = 0.5
    z = np.array([0.3, 0.2, 0.0])        # A_hat, B_hat on the bound, xhat
    x, r = 1.0, 2.0
    u = -(0.3 + 1.0) / 0.2 * x + 1.0 / 0.2 * r     # = 3.5 > 0
    # eps = x - xhat = 1 > 0: the free update P eps u = 1.75 pushes up
    assert law.dynamics(0, z, [x, r])[1] == pytest.approx(P * 1.0 * u)
    # eps < 0: pushes down, projected to zero
    z_down = np.array([0.3, 0.2, 2.0])
    assert law.dynamics(0, z_down, [x, r])[1] == pytest.approx(0.0, abs=1e-12)
    # inside the set the same update is applied
    z_in = np.array([0.3, 0.5, 2.0])
    u_in = -(1.3 / 0.5) * x + 2.0 / 0.5
    assert law.dynamics(0, z_in, [x, r])[1] == pytest.approx(P * (x - 2.0) * u_in)


@pytest.mark.skipif(not NUMBA, reason="numba not installed")
def test_indirect_kernel_compiles_with_numba(rng):
    Am, Bm, B0 = case(rng)
    law = indirect_adaptive_law(Am, Bm, A_0=np.eye(3), B_0=B0)
    assert_compiled_matches(law, np.concatenate([rng.normal(size=9), B0.ravel(), rng.normal(size=3)]),
                            rng.normal(size=5), rtol=1e-10)


def test_estimates_converge_and_gains_meet_the_matching_equations():
    resp, summary = mass_spring_damper()
    # measured: relative errors 1.0e-2 (A) and 2.0e-3 (B) after 60 s,
    # from 0.43 (A) and 0.5 (B) at the start
    assert summary.relative_error["A_hat"] < 0.03
    assert summary.relative_error["B_hat"] < 0.01
    K1, K2 = summary.final["K1"], summary.final["K2"]
    # certainty equivalence on the estimates, then on the true plant
    Ah, Bh = summary.final["A_hat"], summary.final["B_hat"]
    np.testing.assert_allclose(Bh.T @ (Ah - Bh @ K1 - MSD_AM), 0.0, atol=1e-10)
    np.testing.assert_allclose(Bh.T @ (Bh @ K2 - MSD_BM), 0.0, atol=1e-10)
    np.testing.assert_allclose(MSD_A - MSD_B @ K1, MSD_AM, atol=0.05)
    np.testing.assert_allclose(MSD_B @ K2, MSD_BM, atol=0.05)
    assert summary.rms_error < 0.01
    eps = np.array([resp.outputs["x[0]"] - resp.outputs["xhat[0]"],
                    resp.outputs["x[1]"] - resp.outputs["xhat[1]"]])
    assert np.max(np.abs(eps[:, -500:])) < 0.01


def test_satellite_spin_adaptation_beats_the_nominal_design():
    # measured RMS over 10-20 s: 0.945 with the gains frozen at the
    # nominal design, 0.092 adapting at gamma = 100
    _, frozen = satellite_spin(gamma=1e-9)
    _, adapted = satellite_spin()
    assert adapted.rms_error < 0.2 * frozen.rms_error


@pytest.mark.parametrize("kwargs, exc, message", [
    (dict(Am=np.eye(2)), ValueError, "Am: "),
    # the state's dimension is Am's rows (x' = Am x + ...)
    (dict(Am=np.ones((2, 3))), ValueError, "^Am: expected shape 2x2, got 2x3"),
    (dict(Bm=np.ones((3, 1))), ValueError, "Bm: expected shape 2x"),
    (dict(B_0=[[0.0], [0.0]]), ValueError, "B_0: must have full column rank"),
    (dict(gamma_A=0.0), ValueError, "gamma_A: must be > 0"),
    (dict(gamma_B=-1.0), ValueError, "gamma_B: must be > 0"),
    (dict(b_min=5.0), ValueError, "b_min: must be below"),
    (dict(b_min=0.0), ValueError, "b_min: must be > 0"),
    (dict(A_0=np.eye(3)), ValueError, "A_0: expected shape 2x2"),
])
def test_indirect_law_rejects_bad_input(kwargs, exc, message):
    args = dict(Am=MSD_AM, Bm=MSD_BM, A_0=np.zeros((2, 2)), B_0=[[0.0], [1.0]])
    args.update(kwargs)
    with pytest.raises(exc, match=message):
        indirect_adaptive_law(args.pop("Am"), args.pop("Bm"), **args)


# ----------------------------------------------------------------------
# Indirect MRAC: the multi-input projection, its boundary, the defaults.
#
# Values against hand computations: the projection on the set
# lambda_min(sym(B_0' B_hat)) >= b_min for two inputs (not only the
# scalar case, where several wrong rules coincide), the point exactly on
# the bound, and the documented defaults (b_min, gamma_A, gamma_B, Q).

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


def test_the_estimates_are_the_declared_gains_and_not_the_predictor():
    # n = 3, m = 2: A_hat (9) and B_hat (6) are gains, xhat (3) is not
    from mrac_control import gain_layout

    law = indirect_adaptive_law(AM, BM, A_0=np.zeros((3, 3)), B_0=B0)
    assert law.state_labels[15:] == ["xhat[0]", "xhat[1]", "xhat[2]"]
    assert gain_layout(law).tolist() == [True] * 15 + [False] * 3
