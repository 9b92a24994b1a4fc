"""L1 adaptive control (issue 9, item 5): formula, bandwidth, error bound."""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control.kernel.jit import NUMBA
from mrac_control.examples.benchmarks import L1_AM, L1_B, L1_SIGMA, L1_THETA, l1_benchmark
from mrac_control.blocks.l1 import l1_predictor
from _compiled import assert_compiled_matches

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")


def test_predictor_derivative_and_output_match_the_formula(rng):
    n, m = 3, 2
    M = rng.normal(size=(n, n))
    Am = -(M @ M.T + np.eye(n))
    B = rng.normal(size=(n, m))
    pred = l1_predictor(Am, B, gamma=50.0, bound=100.0)
    P = mc.lyapunov_matrix(Am, np.eye(n))
    for _ in range(3):
        xh, x, u = rng.normal(size=n), rng.normal(size=n), rng.normal(size=m)
        Om = rng.normal(size=(m, n + 1))           # far inside the ball
        eta = Om[:, :n] @ x + Om[:, n]
        s = B.T @ P @ (xh - x)
        want = np.concatenate([Am @ xh + B @ (u + eta),
                               (-50.0 * np.outer(s, np.append(x, 1.0))).ravel()])
        z = np.concatenate([xh, Om.ravel()])
        np.testing.assert_allclose(pred.dynamics(0, z, np.concatenate([x, u])), want, rtol=1e-10)
        np.testing.assert_allclose(pred.output(0, z, np.concatenate([x, u])),
                                   np.concatenate([eta, xh]), rtol=1e-12)


def test_projection_removes_the_outward_update_on_the_bound():
    pred = l1_predictor([[-1.0]], [[1.0]], gamma=1.0, bound=1.0, epsilon=0.1)
    # Omega = [theta, sigma] on the sphere of radius 1; x = 1, xhat < x so
    # the free update -s [x, 1] points outward along Omega = [a, a].
    a = 1 / np.sqrt(2)
    dot = pred.dynamics(0, [0.0, a, a], [1.0, 0.0])
    assert dot[1:] @ np.array([a, a]) == pytest.approx(0.0, abs=1e-12)
    inside = pred.dynamics(0, [0.0, 0.1, 0.1], [1.0, 0.0])
    np.testing.assert_allclose(inside[1:], [0.5, 0.5])    # P = 1/2, s = -1/2


@pytest.mark.skipif(not NUMBA, reason="numba not installed")
def test_predictor_kernel_compiles_with_numba(rng):
    pred = l1_predictor(L1_AM, L1_B, gamma=100.0, bound=1.0)
    assert_compiled_matches(pred, np.array([0.1, 0.2, 0.5, 0.6, 0.3]),
                            np.array([1.0, -1.0, 0.5]), rtol=1e-12)


@pytest.fixture(scope="module")
def runs():
    return {c: l1_benchmark(T=10.0, controller=c, gamma=1000.0) for c in ("l1", "mrac")}


def high_band_fraction(resp, omega):
    u = np.asarray(resp.outputs["u[0]"])
    power = np.abs(np.fft.rfft(u - u.mean())) ** 2
    w = 2 * np.pi * np.fft.rfftfreq(u.size, resp.time[1] - resp.time[0])
    return power[w > omega].sum() / power.sum()


def test_control_stays_inside_the_filter_bandwidth(runs):
    # C(s) = 10/(s+10): above 3 w_c the L1 control carries almost no
    # power (measured 0.12 %), MRAC at the same gain 50 times more (6.7 %)
    l1, mrac = high_band_fraction(runs["l1"][0], 30.0), high_band_fraction(runs["mrac"][0], 30.0)
    assert l1 < 0.01
    assert mrac > 5 * l1


def test_predictor_error_obeys_the_lyapunov_bound(runs):
    resp, _ = runs["l1"]
    labels = resp.state_labels
    x = np.array([resp.outputs["x[0]"], resp.outputs["x[1]"]])
    xh = np.array([resp.outputs["xhat[0]"], resp.outputs["xhat[1]"]])
    Om = np.array([resp.states[labels.index(f"l1_predictor_Omega[0,{c}]")] for c in range(3)])
    P = mc.lyapunov_matrix(L1_AM, np.eye(2))
    err = xh - x
    Om_star = np.append(L1_THETA, L1_SIGMA)
    V = np.einsum("it,ij,jt->t", err, P, err) + np.sum((Om - Om_star[:, None]) ** 2, axis=0) / 1000.0
    assert np.all(np.diff(V) <= 1e-6 * V[0])
    lam = np.linalg.eigvalsh(P)[0]
    tight = np.sqrt(V[0] / lam)           # x~(0) = 0: V(0) = |Omega*|^2 / Gamma
    norm = np.linalg.norm(err, axis=0)
    assert np.max(norm) <= tight
    law = mc.l1_adaptive_law(L1_AM, L1_B, gamma=1000.0)
    assert tight <= mc.block_info(law)["predictor_bound"]
    assert np.max(np.linalg.norm(Om, axis=0)) <= 10.0


def test_l1_interconnects_by_name_and_has_unit_dc_gain():
    law = mc.l1_adaptive_law(L1_AM, L1_B)
    assert law.input_labels == ["x[0]", "x[1]", "r[0]"]
    assert law.output_labels[:2] == ["u[0]", "eta_hat[0]"]
    assert [s.name for s in law.syslist] == ["predictor", "gain", "filter"]
    # k_g = -1 / (C Am^-1 B) = 1 for this Am (C = [1, 0])
    assert mc.block_info(law)["reference_gain"][0, 0] == pytest.approx(1.0)


@pytest.mark.parametrize("kwargs, exc, message", [
    (dict(lowpass=ct.tf([1.0, 1.0], [1.0, 2.0])), ValueError, "lowpass: must be strictly proper"),
    (dict(lowpass=ct.tf([1.0], [1.0, -1.0])), ValueError, "lowpass: must be stable"),
    (dict(lowpass=ct.tf([2.0], [1.0, 1.0])), ValueError, "lowpass: must have unit DC gain"),
    (dict(lowpass=0.0), ValueError, "lowpass: must be > 0"),
    (dict(lowpass="fast"), TypeError, "lowpass: expected"),
    (dict(gamma=-1.0), ValueError, "gamma: must be > 0"),
    (dict(bound=0.0), ValueError, "bound: must be > 0"),
    (dict(Am=np.eye(2)), ValueError, "Am: "),
    (dict(C=[[0.0, 1.0]]), ValueError, "C: C Am"),
])
def test_l1_rejects_bad_input(kwargs, exc, message):
    args = dict(Am=L1_AM, B=L1_B)
    args.update(kwargs)
    with pytest.raises(exc, match=message):
        mc.l1_adaptive_law(args.pop("Am"), args.pop("B"), **args)
