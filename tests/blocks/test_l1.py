"""L1 adaptive control (issue 9, item 5): formula, bandwidth, error bound."""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control.kernel.jit import NUMBA
from mrac_control.examples.benchmarks import L1_AM, L1_B, L1_SIGMA, L1_THETA, l1_benchmark
from mrac_control.blocks.l1 import l1_predictor
from _compiled import assert_compiled_matches
import scipy.linalg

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
    return {c: l1_benchmark(horizon=10.0, controller=c, gamma=1000.0) for c in ("l1", "mrac")}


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


# -- an unknown input gain (Hovakimyan & Cao, Section 2.2) ----------------

#: The set [omega_l, omega_u] of the tests: centre 1.45, half-width 1.05;
#: the inner interval of the projection (epsilon 0.1) is 1.45 +- 1.001,
#: which holds both true gains 0.5 and 2.
GAIN_SET = (0.4, 2.5)
K = 10.0                      # k of k D(s) = k/s


def test_unknown_gain_predictor_derivative_matches_the_formula(rng):
    n, m = 2, 2
    Am = np.array([[-2.0, 1.0], [0.0, -3.0]])
    B = rng.normal(size=(n, m))
    pred = l1_predictor(Am, B, gamma=40.0, bound=100.0, input_gain=GAIN_SET)
    assert pred.state_labels[-2:] == ["omega_hat[0]", "omega_hat[1]"]
    assert mc.initial_state(pred)[-2:].tolist() == [1.0, 1.0]
    assert mc.gain_layout(pred)[-2:].all()
    P = mc.lyapunov_matrix(Am, np.eye(n))
    xh, x, u = rng.normal(size=n), rng.normal(size=n), rng.normal(size=m)
    Om = rng.normal(size=(m, n + 1))
    w = np.array([1.2, 1.7])                   # inside the inner interval
    eta = Om[:, :n] @ x + Om[:, n] + w * u
    s = B.T @ P @ (xh - x)
    want = np.concatenate([Am @ xh + B @ eta,
                           (-40.0 * np.outer(s, np.append(x, 1.0))).ravel(),
                           -40.0 * s * u])
    z = np.concatenate([xh, Om.ravel(), w])
    np.testing.assert_allclose(pred.dynamics(0, z, np.concatenate([x, u])),
                               want, rtol=1e-10)
    np.testing.assert_allclose(pred.output(0, z, np.concatenate([x, u])),
                               np.concatenate([eta, xh]), rtol=1e-12)


@pytest.mark.parametrize("edge, outward", [(2.5, 1.0), (0.4, -1.0)])
def test_unknown_gain_projection_stops_at_the_ends_of_the_set(edge, outward):
    # scalar plant, P = 1/2: s = (xhat - x)/2; with xhat - x = -2 outward
    # the free update gamma * (-s) * u = u points out of the set
    pred = l1_predictor([[-1.0]], [[1.0]], gamma=1.0, bound=5.0,
                        input_gain=GAIN_SET)
    z = [0.0, 0.0, 0.0, edge]
    free = pred.dynamics(0, z, [2.0, outward])
    assert free[3] == pytest.approx(0.0, abs=1e-12)
    inward = pred.dynamics(0, z, [2.0, -outward])
    assert inward[3] == pytest.approx(-outward)     # inward: unchanged
    inside = pred.dynamics(0, [0.0, 0.0, 0.0, 1.45], [2.0, outward])
    assert inside[3] == pytest.approx(outward)


@pytest.mark.skipif(not NUMBA, reason="numba not installed")
def test_unknown_gain_predictor_compiles_with_numba():
    pred = l1_predictor(L1_AM, L1_B, gamma=100.0, bound=1.0,
                        input_gain=GAIN_SET)
    assert_compiled_matches(pred, np.array([0.1, 0.2, 0.5, 0.6, 0.3, 2.4]),
                            np.array([1.0, -1.0, 0.5]), rtol=1e-12)


def _gain_plant(w):
    # x' = Am x + B (w u + theta'x + sigma), sigma through the input d = 1
    return ct.ss(L1_AM + L1_B @ L1_THETA[None, :],
                 np.hstack([w * L1_B, L1_SIGMA * L1_B]), np.eye(2), 0,
                 inputs=["u[0]", "d"], outputs=["x[0]", "x[1]"],
                 states=["p[0]", "p[1]"], name="plant")


def _reference_system(w, kg):
    # Hovakimyan & Cao's reference system for constant unknowns: the
    # plant under u_ref = k D(s) (kg r - w u_ref - theta'x - sigma), an
    # LTI low-pass loop, C(s) = w k / (s + w k)
    A = np.block([[L1_AM + L1_B @ L1_THETA[None, :], w * L1_B],
                  [-K * L1_THETA[None, :], np.array([[-K * w]])]])
    Bu = np.block([[np.zeros((2, 1)), L1_SIGMA * L1_B],
                   [np.array([[K * kg, -K * L1_SIGMA]])]])
    return ct.ss(A, Bu, np.eye(3), 0)


@pytest.fixture(scope="module", params=[0.5, 2.0], ids=["w=0.5", "w=2"])
def gain_run(request):
    w = request.param
    law = mc.l1_adaptive_law(L1_AM, L1_B, gamma=1000.0, lowpass=K,
                             input_gain=GAIN_SET)
    loop = ct.interconnect(
        [_gain_plant(w), law], inputs=["r[0]", "d"],
        outputs=["x[0]", "x[1]", "u[0]", "xhat[0]", "xhat[1]",
                 "eta_hat[0]"])
    t = np.linspace(0.0, 8.0, 1601)
    U = np.ones((2, t.size))                   # r = 1 (a step), d = 1
    resp = mc.simulate(loop, t, U, engine="generated", rtol=1e-8,
                       atol=1e-10)
    ref = ct.forced_response(_reference_system(w, mc.block_info(law)["reference_gain"][0, 0]),
                             t, U)
    return w, law, resp, ref


def test_unknown_gain_predictor_error_bound_holds(gain_run):
    w, law, resp, _ = gain_run
    labels = resp.state_labels
    x, xh = resp.outputs[:2], resp.outputs[3:5]
    Om = np.array([resp.states[labels.index(f"l1_predictor_Omega[0,{c}]")]
                   for c in range(3)])
    wh = resp.states[labels.index("l1_predictor_omega_hat[0]")]
    P = mc.lyapunov_matrix(L1_AM, np.eye(2))
    lam = np.linalg.eigvalsh(P)[0]
    # the closed form of the general bound: m = 1, b = 10, Gamma = 1000
    general = np.sqrt((4 * 10.0 ** 2 + (2.5 - 0.4) ** 2) / (1000.0 * lam))
    assert mc.block_info(law)["predictor_bound"] == pytest.approx(general, rel=1e-12)
    # V = x~'P x~ + (|Omega~|^2 + omega~^2)/Gamma never increases; from
    # x~(0) = 0, Omega(0) = 0, omega_hat(0) = 1 the tight bound is
    # sqrt(V(0)/lambda_min(P))
    err = xh - x
    Om_star = np.append(L1_THETA, L1_SIGMA)
    V = (np.einsum("it,ij,jt->t", err, P, err)
         + (np.sum((Om - Om_star[:, None]) ** 2, axis=0)
            + (wh - w) ** 2) / 1000.0)
    assert V[0] == pytest.approx((Om_star @ Om_star + (1 - w) ** 2) / 1000.0)
    assert np.all(np.diff(V) <= 1e-6 * V[0])
    tight = np.sqrt(V[0] / lam)
    norm = np.linalg.norm(err, axis=0)
    assert np.max(norm) <= tight <= general
    assert np.max(norm) > 0.01 * tight      # the bound is not vacuous here
    assert 0.4 <= wh.min() and wh.max() <= 2.5


def _high_band(signal, time, omega):
    power = np.abs(np.fft.rfft(signal - signal.mean())) ** 2
    freq = 2 * np.pi * np.fft.rfftfreq(signal.size, time[1] - time[0])
    return power[freq > omega].sum(), power.sum()


def test_unknown_gain_control_follows_the_low_pass_reference_system(gain_run):
    # Hovakimyan & Cao, Theorem 2.2.2: u approaches the reference system's
    # u_ref, the output of an LTI loop with C(s) = w k/(s + w k), as Gamma
    # grows. Above 3 w_u k = 75 rad/s, where C(s) passes a third at most,
    # the control carries no more power than u_ref (measured 0.99 and
    # 0.97 times), and what adaptation adds, u - u_ref, has under 1 % of
    # its power there (0.26 %, 0.03 %)
    w, law, resp, ref = gain_run
    u, u_ref = resp.outputs[2], ref.outputs[2]
    high = 3 * GAIN_SET[1] * K
    u_high, _ = _high_band(u, resp.time, high)
    ref_high, _ = _high_band(u_ref, resp.time, high)
    assert u_high <= 1.1 * ref_high
    diff_high, diff_all = _high_band(u - u_ref, resp.time, high)
    assert diff_high < 0.01 * diff_all
    # at rest x~ = 0 and u' = 0 give eta_hat = eta = k_g r: the reference
    # system's equilibrium
    np.testing.assert_allclose(u[-1], u_ref[-1], rtol=1e-3)
    # the control's rate u' = k (k_g r - eta_hat) is bounded by the
    # projection sets: |eta_hat| <= omega_u |u| + b |[x; 1]|
    rate = K * (mc.block_info(law)["reference_gain"][0, 0] - resp.outputs[5])
    phi = np.linalg.norm(np.vstack([resp.outputs[:2], np.ones(u.size)]),
                         axis=0)
    assert np.all(np.abs(rate) <= K * (abs(mc.block_info(law)["reference_gain"][0, 0])
                                       + GAIN_SET[1] * np.abs(u)
                                       + 10.0 * phi))


@pytest.mark.parametrize("kwargs, message", [
    (dict(input_gain=(2.0, 1.0)), "input_gain: expected"),
    (dict(input_gain=(0.0, 1.0)), "input_gain: expected"),
    (dict(input_gain=(1.0,)), "input_gain: expected 2 entries"),
    (dict(input_gain=GAIN_SET, lowpass=ct.tf([1.0], [1.0, 1.0])),
     "lowpass: with an unknown input gain"),
    (dict(input_gain=GAIN_SET, lowpass=-1.0), "lowpass: must be > 0"),
])
def test_unknown_gain_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        mc.l1_adaptive_law(L1_AM, L1_B, **kwargs)


# ----------------------------------------------------------------------
# The L1 predictor's documented parameters (Lyapunov weight, defaults).

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")

AM = np.array([[0.0, 1.0], [-1.0, -1.4]])
B = np.array([[0.0, 1.0], [1.0, 0.5]])       # two inputs


def test_predictor_parameters_and_their_defaults():
    Q = np.diag([2.0, 5.0])
    pred = l1_predictor(AM, B, gamma=50.0, bound=3.0, Q=Q)
    np.testing.assert_allclose(pred.params["l1_P"],
                               scipy.linalg.solve_continuous_lyapunov(AM.T, -Q),
                               rtol=1e-12)
    assert pred.params["l1_gamma"] == 50.0 and pred.params["l1_bound"] == 3.0
    default = l1_predictor(AM, B, gamma=50.0, bound=3.0)
    np.testing.assert_allclose(default.params["l1_P"],
                               scipy.linalg.solve_continuous_lyapunov(
                                   AM.T, -np.eye(2)), rtol=1e-12)
    assert default.params["l1_epsilon"] == 0.1
    assert default.name == "predictor"
    with pytest.raises(ValueError, match="^gamma: must be > 0"):
        l1_predictor(AM, B, gamma=0.0, bound=3.0)
    with pytest.raises(ValueError, match="^Am: not Hurwitz"):
        l1_predictor(-AM, B, gamma=1.0, bound=3.0)


def test_predictor_follows_the_model_with_zero_estimates():
    # Omega = 0: eta_hat = 0 and xhat' = Am xhat + B u (the first n states)
    pred = l1_predictor(AM, B, gamma=50.0, bound=3.0)
    n, m = 2, 2
    xh = np.array([0.3, -0.2])
    z = np.concatenate([xh, np.zeros(pred.nstates - n)])
    x, u = np.array([0.1, 0.4]), np.array([0.5, -1.0])
    v = np.concatenate([x, u])
    np.testing.assert_allclose(pred.dynamics(0.0, z, v)[:n], AM @ xh + B @ u,
                               rtol=1e-13)
    np.testing.assert_allclose(pred.output(0.0, z, v)[:m + n],
                               np.concatenate([np.zeros(m), xh]), atol=1e-15)


@pytest.mark.parametrize("m, gain, want", [
    # P = diag(5, 2): lambda_min 2; b = 3, Gamma = 9
    (1, None, np.sqrt(4 * 9 / (9 * 2))),                 # sqrt(2)
    (2, None, np.sqrt(2 * 4 * 9 / (9 * 2))),             # m inputs: x m
    (1, (0.5, 1.5), np.sqrt((4 * 9 + 1.0) / (9 * 2))),   # omega spread 1
])
def test_predictor_error_bound_is_the_lemmas_closed_form(m, gain, want):
    from mrac_control.blocks.l1 import predictor_error_bound

    params = {"l1_P": np.diag([5.0, 2.0]), "l1_bound": 3.0, "l1_gamma": 9.0}
    if gain is not None:
        params.update(l1_input_gain=True, l1_omega_l=gain[0],
                      l1_omega_u=gain[1])
    assert predictor_error_bound(params, m) == pytest.approx(want, rel=1e-14)
    # an input gain declared known has no spread, whatever its interval
    params.update(l1_input_gain=False, l1_omega_l=0.1, l1_omega_u=9.0)
    assert predictor_error_bound(params, 1) == pytest.approx(np.sqrt(2.0),
                                                             rel=1e-14)
