"""Discrete-time blocks: ZOH reference model, dlyap, sampled laws."""

import control as ct
import numpy as np
import pytest
import scipy.linalg

import mrac_control as mc
from mrac_control.blocks.gain_packing import pack_gains
from mrac_control.blocks.discrete import discretize, sample_static
from mrac_control.blocks.discrete import DISCRETIZATIONS

# a reference model with a complex pair, so that exp(Am Ts) is not diagonal
AM = np.array([[0.0, 1.0, 0.0], [-4.0, -1.2, 0.0], [0.0, 0.0, -3.0]])
BM = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]])
TS = 0.05


def van_loan(A, B, Ts):
    """(exp(A Ts), int_0^Ts exp(A s) ds B) from one matrix exponential."""
    n, p = B.shape
    M = np.zeros((n + p, n + p))
    M[:n, :n], M[:n, n:] = A, B
    E = scipy.linalg.expm(M * Ts)
    return E[:n, :n], E[:n, n:]


def test_reference_model_is_the_exact_zoh_discretisation():
    model = mc.reference_model(AM, BM, dt=TS)
    Ad, Bd = van_loan(AM, BM, TS)
    assert model.dt == TS and model.name == "refmodel"
    np.testing.assert_allclose(model.A, Ad, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(model.B, Bd, rtol=1e-12, atol=1e-14)
    ref = ct.sample_system(ct.ss(AM, BM, np.eye(3), np.zeros((3, 2))), TS)
    np.testing.assert_allclose(model.A, ref.A, atol=1e-14)
    assert list(model.input_labels) == ["r[0]", "r[1]"]
    assert list(model.state_labels) == ["xm[0]", "xm[1]", "xm[2]"]


@pytest.mark.parametrize("dt", [None, 0])
def test_reference_model_continuous_by_default(dt):
    model = mc.reference_model(AM, BM, dt=dt)
    assert ct.isctime(model, strict=True)
    np.testing.assert_array_equal(model.A, AM)


def test_discrete_lyapunov_matrix_solves_the_discrete_equation():
    model = mc.reference_model(AM, BM, dt=TS)
    Q = np.diag([3.0, 1.0, 2.0])
    Ad = model.A
    for P in (mc.lyapunov_matrix(model, Q), mc.lyapunov_matrix(Ad, Q, dt=TS)):
        np.testing.assert_allclose(Ad.T @ P @ Ad - P, -Q, atol=1e-10)
        # independent: the series sum_k (Ad^T)^k Q Ad^k
        series, term = np.zeros((3, 3)), Q.copy()
        for _ in range(4000):
            series += term
            term = Ad.T @ term @ Ad
        np.testing.assert_allclose(P, series, rtol=1e-8)
    np.testing.assert_allclose(mc.lyapunov_matrix(Ad, Q, dt=TS),
                               ct.dlyap(Ad.T, Q), rtol=1e-10)


def test_lyapunov_matrix_rejects_a_contradicting_dt_and_unstable_models():
    model = mc.reference_model(AM, BM, dt=TS)
    with pytest.raises(ValueError, match=r"^dt:"):
        mc.lyapunov_matrix(model, np.eye(3), dt=0)
    with pytest.raises(ValueError, match=r"^Am: not Schur"):
        mc.lyapunov_matrix(np.diag([0.5, 1.2, 0.1]), np.eye(3), dt=TS)
    # a Hurwitz matrix is not a discrete model: eigenvalue -3 is outside
    with pytest.raises(ValueError, match=r"^Am: not Schur"):
        mc.lyapunov_matrix(AM, np.eye(3), dt=TS)


def test_discrete_report_maps_poles_and_decay_from_the_z_plane():
    Am = np.diag([-10.0, -2.0, -50.0])
    Q = np.diag([100.0, 10.0, 10.0])
    cont = mc.reference_model_report(Am, Q)
    disc = mc.reference_model_report(mc.reference_model(Am, np.eye(3), dt=TS), Q)
    assert disc.dt == TS and cont.dt is None
    np.testing.assert_allclose(np.sort(disc.poles.real),
                               np.sort(np.exp(np.diag(Am) * TS)), rtol=1e-12)
    # ZOH maps s to z = exp(s Ts) exactly, so the s-plane data agree
    np.testing.assert_allclose(np.sort(disc.time_constants),
                               np.sort(cont.time_constants), rtol=1e-10)
    np.testing.assert_allclose(np.sort(disc.wn), np.sort(cont.wn), rtol=1e-10)
    # per mode V_i[k+1] = z_i^2 V_i[k]: the best rate is 2 * 2 = 4 1/s
    assert disc.decay_rate_best == pytest.approx(4.0, rel=1e-10)
    # alpha = -ln(1 - lambda_min(Q)/lambda_max(P)) / Ts with P_ii = q_i/(1-z_i^2)
    z = np.exp(np.diag(Am) * TS)
    P_max = max(np.diag(Q) / (1 - z ** 2))
    assert disc.decay_rate == pytest.approx(-np.log(1 - 10 / P_max) / TS)
    assert "z-plane" in disc._repr_markdown_() and "Am^T P Am - P" in str(disc)


def test_discrete_report_bound_holds_along_the_discrete_error():
    model = mc.reference_model(AM, BM, dt=TS)
    rep = mc.reference_model_report(model, np.eye(3))
    rng = np.random.default_rng(1)
    e = rng.normal(size=3)
    V0 = e @ rep.P @ e
    for k in range(200):
        assert e @ rep.P @ e <= rep.V_bound(k * TS, V0) * (1 + 1e-12)
        e = model.A @ e


def test_report_refuses_mixed_time_bases():
    model = mc.reference_model(AM, BM, dt=TS)
    plant = ct.ss(AM, BM, np.eye(3), 0)
    with pytest.raises(ValueError, match=r"^plant:"):
        mc.reference_model_report(model, plant=plant)
    with pytest.raises(ValueError, match=r"^dt:"):
        mc.reference_model_report(model, dt=0.1)


# --- sampled adaptive laws ----------------------------------------------

B = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
P = np.diag([5.0, 2.5, 0.1])


def hand_rate(K1, K2, x, xm, r):
    """(B^T B)^-1 B^T P e x^T and -(...) r^T, written out."""
    s = np.linalg.solve(B.T @ B, B.T @ P @ (x - xm))
    return np.outer(s, x), -np.outer(s, r)


def test_euler_law_steps_by_ts_times_the_continuous_rate():
    law = mc.adaptive_law(B, P, dt=TS)
    assert law.dt == TS
    assert mc.block_info(law)["sampling"] == {"dt": TS, "rule": "euler"}
    rng = np.random.default_rng(0)
    K1, K2 = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    x, xm, r = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    v = np.concatenate([x, xm, r])
    z = pack_gains(K1, K2)
    d1, d2 = hand_rate(K1, K2, x, xm, r)
    np.testing.assert_allclose(law.dynamics(0, z, v),
                               pack_gains(K1 + TS * d1, K2 + TS * d2))
    np.testing.assert_allclose(law.output(0, z, v), -K1 @ x + K2 @ r)


def test_trapezoidal_law_is_the_tustin_integrator_of_the_rate():
    # scalar law: B = 1, P = p, xm = 0, r = 0: K1' = p x^2
    p, Ts = 2.0, 0.1
    law = mc.adaptive_law([[1.0]], [[p]], K1_0=[[0.3]], K2_0=[[0.0]], dt=Ts,
                          discretization="trapezoidal")
    xs = np.sin(np.arange(30) * 0.4) + 1.5
    z, used = mc.initial_state(law).copy(), []
    for x in xs:
        v = np.array([x, 0.0, 0.0])
        used.append(-law.output(0, z, v)[0] / x)
        z = law.dynamics(0, z, v)
    tustin = ct.sample_system(ct.tf([1], [1, 0]), Ts, method="tustin")
    ref = ct.forced_response(tustin, np.arange(30) * Ts, p * xs ** 2)
    np.testing.assert_allclose(used, 0.3 + ref.outputs, rtol=1e-12)


def test_sampled_sigma_modification_follows_its_formula():
    sigma = 0.7
    law = mc.adaptive_law(B, P, modification=mc.sigma_modification(sigma), dt=TS)
    rng = np.random.default_rng(3)
    K1, K2 = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    x, xm, r = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    d1, d2 = hand_rate(K1, K2, x, xm, r)
    new = law.dynamics(0, pack_gains(K1, K2), np.concatenate([x, xm, r]))
    np.testing.assert_allclose(new, pack_gains(K1 + TS * (d1 - sigma * K1),
                                                  K2 + TS * (d2 - sigma * K2)))


@pytest.mark.parametrize("kwargs, pattern", [
    ({"dt": -0.1}, r"^dt: must be > 0"),
    ({"dt": True}, r"^dt: needs a sample time"),
    ({"discretization": "euler"}, r"^discretization: needs a sample time"),
    ({"dt": 0.1, "discretization": "rk4"}, r"^discretization: unknown"),
])
def test_bad_sampling_arguments_of_the_law(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        mc.adaptive_law(B, P, **kwargs)


@pytest.mark.parametrize("dt", [-0.05, True])
def test_bad_sample_time_of_the_reference_model(dt):
    with pytest.raises(ValueError, match=r"^dt:"):
        mc.reference_model(AM, BM, dt=dt)


def test_discretize_law_refuses_discrete_and_static_blocks():
    law = mc.adaptive_law(B, P, dt=TS)
    with pytest.raises(ValueError, match=r"^law: must be continuous"):
        mc.discretize_law(law, TS)
    static = ct.nlsys(None, lambda t, x, u, params: u, inputs=1, outputs=1)
    with pytest.raises(ValueError, match=r"^law: has no states"):
        mc.discretize_law(static, TS)


def test_create_mrac_iosystem_refuses_a_discrete_reference_model():
    plant = ct.ss(AM, B[:, :2] + BM[:, :2], np.eye(3), 0, inputs=["u[0]", "u[1]"],
                  outputs=[f"x[{i}]" for i in range(3)])
    with pytest.raises(ValueError, match=r"^refmodel: is discrete-time.*sampled_system"):
        mc.create_mrac_iosystem(plant, mc.reference_model(AM, BM, dt=TS))


def test_continuous_robot_models_refuse_a_sample_time():
    from mrac_control import twr
    for make in (lambda: twr.unicycle("a", dt=0.05),
                 lambda: twr.error_dynamics(dt=0.05),
                 lambda: twr.realistic_robot(dt=0.05)):
        with pytest.raises(ValueError, match=r"^dt: .* continuous-time model"):
            make()
    assert ct.isctime(twr.unicycle("a", dt=0), strict=True)


def test_linearized_plant_with_dt_is_its_zoh_discretisation():
    from mrac_control import twr
    cont = twr.linearized_plant(2.0, 0.5)
    disc = twr.linearized_plant(2.0, 0.5, dt=TS)
    Ad, Bd = van_loan(cont.A, cont.B, TS)
    assert disc.dt == TS and disc.name == "twr_plant"
    np.testing.assert_allclose(disc.A, Ad, atol=1e-14)
    np.testing.assert_allclose(disc.B, Bd, atol=1e-14)


def test_create_mrac_iosystem_refuses_a_sampled_law():
    plant = ct.ss(AM, B[:, :2] + BM[:, :2], np.eye(3), 0, inputs=["u[0]", "u[1]"],
                  outputs=[f"x[{i}]" for i in range(3)])
    with pytest.raises(ValueError, match=r"^law_options: 'dt'"):
        mc.create_mrac_iosystem(plant, mc.reference_model(AM, BM),
                                law_options={"dt": TS})


# ----------------------------------------------------------------------
# Sampled laws: a gain-dependent rate under both rules, the dispatch.
#
# The trapezoidal rule's two half steps checked where the rate depends on
# the gains (sigma modification: there the rule is not the Tustin
# integrator, and a rule that reuses one rate would pass the paper-law
# test); `discretize` on each kind of block; the documented defaults.

B = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
P = np.diag([5.0, 2.5, 0.1])
TS = 0.05
SIGMA = 0.7


def sigma_rate(K1, K2, x, xm, r):
    """The sigma-modified rate, written out: the paper's rate - sigma K."""
    s = np.linalg.solve(B.T @ B, B.T @ P @ (x - xm))
    return np.outer(s, x) - SIGMA * K1, -np.outer(s, r) - SIGMA * K2


def _case(seed):
    rng = np.random.default_rng(seed)
    K1, K2 = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    x, xm, r = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    return K1, K2, x, xm, r


def test_trapezoidal_rule_with_a_gain_dependent_rate():
    law = mc.adaptive_law(B, P, modification=mc.sigma_modification(SIGMA), dt=TS,
                          discretization="trapezoidal")
    assert mc.block_info(law)["sampling"] == {"dt": TS, "rule": "trapezoidal"}
    Z1, Z2, x, xm, r = _case(4)
    v = np.concatenate([x, xm, r])
    h = TS / 2
    # K = z + h f(z); z+ = K + h f(K); u = -K1 x + K2 r
    f1, f2 = sigma_rate(Z1, Z2, x, xm, r)
    K1, K2 = Z1 + h * f1, Z2 + h * f2
    g1, g2 = sigma_rate(K1, K2, x, xm, r)
    z = pack_gains(Z1, Z2)
    np.testing.assert_allclose(law.dynamics(0, z, v),
                               pack_gains(K1 + h * g1, K2 + h * g2),
                               rtol=1e-12)
    np.testing.assert_allclose(law.output(0, z, v), -K1 @ x + K2 @ r,
                               rtol=1e-12)
    # output and update at another sample (the shared cache is per sample)
    v2 = np.concatenate([xm, x, r])
    f1, f2 = sigma_rate(Z1, Z2, xm, x, r)
    np.testing.assert_allclose(law.output(0, z, v2),
                               -(Z1 + h * f1) @ xm + (Z2 + h * f2) @ r,
                               rtol=1e-12)


def test_euler_is_the_default_rule_and_keeps_the_laws_signals():
    cont = mc.adaptive_law(B, P, modification=mc.sigma_modification(SIGMA))
    law = mc.discretize_law(cont, TS)
    assert mc.block_info(law)["sampling"] == {"dt": TS, "rule": "euler"}
    assert law.dt == TS and law.name == cont.name
    assert law.input_labels == cont.input_labels
    assert law.output_labels == cont.output_labels
    assert law.state_labels == cont.state_labels
    np.testing.assert_array_equal(mc.gain_layout(law), mc.gain_layout(cont))
    np.testing.assert_array_equal(mc.initial_state(law), mc.initial_state(cont))
    K1, K2, x, xm, r = _case(6)
    d1, d2 = sigma_rate(K1, K2, x, xm, r)
    np.testing.assert_allclose(
        law.dynamics(0, pack_gains(K1, K2), np.concatenate([x, xm, r])),
        pack_gains(K1 + TS * d1, K2 + TS * d2), rtol=1e-12)
    assert set(DISCRETIZATIONS) == {"euler", "trapezoidal"}


def test_discretize_law_without_a_sample_time_returns_the_law():
    cont = mc.adaptive_law(B, P)
    assert mc.discretize_law(cont, None) is cont
    assert mc.discretize_law(cont, 0) is cont
    with pytest.raises(ValueError, match="^discretization: needs a sample"):
        mc.discretize_law(cont, None, rule="euler")
    with pytest.raises(TypeError, match="^discretization: expected a name"):
        mc.discretize_law(cont, TS, rule=1)
    with pytest.raises(TypeError, match="^law: expected"):
        mc.discretize_law("law", TS)


def test_discretize_dispatches_on_the_kind_of_block():
    A = np.array([[0.0, 1.0], [-2.0, -0.5]])
    Bs = np.array([[0.0], [1.0]])
    model = ct.ss(A, Bs, np.eye(2), 0, name="model")
    sampled = discretize(model, TS)
    expected = ct.sample_system(model, TS, method="zoh")
    assert sampled.dt == TS and sampled.name == "model"
    np.testing.assert_allclose(sampled.A, expected.A, rtol=1e-12)
    np.testing.assert_allclose(sampled.B, expected.B, rtol=1e-12)
    # already at Ts: the same object; at another Ts: refused
    assert discretize(sampled, TS) is sampled
    with pytest.raises(ValueError, match="^block: 'model' is sampled at"):
        discretize(sampled, 2 * TS)
    # a static gain of python-control's dt=None is returned as is
    gain = ct.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)),
                 [[2.0, -1.0]], dt=None)
    assert discretize(gain, TS) is gain
    # a continuous static gain (dt=0) is relabelled, its D kept
    cgain = ct.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)),
                  [[2.0, -1.0]], name="k", dt=0)
    static = discretize(cgain, TS)
    assert static.dt == TS and static.nstates == 0 and static.name == "k"
    np.testing.assert_array_equal(static.D, [[2.0, -1.0]])
    # a law goes through discretize_law with the rule given
    law = discretize(mc.adaptive_law(B, P), TS, "trapezoidal")
    assert mc.block_info(law)["sampling"] == {"dt": TS, "rule": "trapezoidal"}


def test_sample_static_of_a_function_block():
    block = ct.nlsys(None, lambda t, x, u, params: params["k"] * u,
                     inputs=["a"], outputs=["b"], params={"k": 3.0}, name="f")
    sampled = sample_static(block, TS)
    assert sampled.dt == TS and sampled.name == "f"
    assert sampled.input_labels == ["a"] and sampled.output_labels == ["b"]
    assert sampled.output(0, [], [2.0])[0] == 6.0
    with pytest.raises(ValueError, match="^dt:"):
        sample_static(block, 0)
    with pytest.raises(TypeError, match="^block:"):
        sample_static("f", TS)
    with pytest.raises(ValueError, match="^block: 'sys.*has 1 states"):
        sample_static(ct.ss(-1, 1, 1, 0, name="sys"), TS)
