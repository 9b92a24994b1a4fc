"""The adaptive law with uncertainty features, law forms and a switch.

Each case compares the block's derivative and output with the law
written out by hand from its definition (issue 9, items 1-3):
u = -K1 x + K2 r - W^T phi, K1' = s x^T Gx, K2' = -s r^T Gr,
W' = Gw phi s^T, s = S e.
"""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control.kernel.jit import NUMBA
from mrac_control.kernel.kernel import kernel_of
from _compiled import assert_compiled_matches


def spd(rng, size):
    M = rng.normal(size=(size, size))
    return M @ M.T + np.eye(size)


def by_formula(B, P, K1, K2, W, x, xm, r, phi, gx, gr, gw, form="paper"):
    """The law's derivative and outputs, from the formulas above."""
    e = x - xm
    s = (B.T @ P @ e if form == "transpose"
         else np.linalg.solve(B.T @ B, B.T @ P @ e))
    K1dot = np.outer(s, x) @ gx
    K2dot = -np.outer(s, r) @ gr
    Wdot = gw @ np.outer(phi, s)
    u = -K1 @ x + K2 @ r - W.T @ phi
    return np.concatenate([K1dot.ravel(), K2dot.ravel(), Wdot.ravel()]), u, W.T @ phi


def rbf_by_hand(x, centers, width, bias):
    values = [np.exp(-np.sum((x - c) ** 2) / (2 * width ** 2)) for c in centers]
    return np.array(values + ([1.0] if bias else []))


FEATURES = ["bias", "states", "rbf", "rbf_bias", "external", "custom"]


def make_features(kind, n, rng):
    """Return (features argument, phi(x, extra) by hand, q)."""
    if kind == "bias":
        return "bias", lambda x, ext: np.ones(1), 1
    if kind == "states":
        return "states", lambda x, ext: x.copy(), n
    if kind in ("rbf", "rbf_bias"):
        centers, width, bias = rng.normal(size=(4, n)), 0.7, kind == "rbf_bias"
        return (mc.rbf(centers, width, bias=bias),
                lambda x, ext: rbf_by_hand(x, centers, width, bias), 4 + bias)
    if kind == "external":
        return mc.external_features(3), lambda x, ext: ext, 3
    func = lambda x: np.array([np.sin(x[0]), x[0] * abs(x[-1])])  # noqa: E731
    return mc.custom_features(func, 2), lambda x, ext: func(x), 2


@pytest.mark.parametrize("form", ["paper", "transpose"])
@pytest.mark.parametrize("kind", FEATURES)
@pytest.mark.parametrize("n, m, p", [(3, 2, 1), (2, 1, 1)])
def test_derivative_and_output_match_the_formula(rng, kind, form, n, m, p):
    B, P = rng.normal(size=(n, m)), spd(rng, n)
    gx, gr = spd(rng, n), 0.4 * np.eye(p)
    feats, phi_of, q = make_features(kind, n, rng)
    gw = spd(rng, q)
    law = mc.adaptive_law(B, P, K2_0=np.zeros((m, p)), gamma_x=gx, gamma_r=0.4,
                          features=feats, gamma_w=gw, law_form=form)
    assert law.state_labels[-q * m:] == [f"W[{k},{j}]" for k in range(q) for j in range(m)]
    assert law.output_labels == [f"u[{j}]" for j in range(m)] + [f"u_ad[{j}]" for j in range(m)]
    for _ in range(3):
        K1, K2, W = rng.normal(size=(m, n)), rng.normal(size=(m, p)), rng.normal(size=(q, m))
        x, xm, r = rng.normal(size=n), rng.normal(size=n), rng.normal(size=p)
        ext = rng.normal(size=q) if kind == "external" else np.zeros(0)
        gains = np.concatenate([K1.ravel(), K2.ravel(), W.ravel()])
        signals = np.concatenate([x, xm, r, ext])
        dot, u, u_ad = by_formula(B, P, K1, K2, W, x, xm, r, phi_of(x, ext),
                                  gx, gr, gw, form)
        np.testing.assert_allclose(law.dynamics(0.0, gains, signals), dot,
                                   rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(law.output(0.0, gains, signals),
                                   np.concatenate([u, u_ad]), rtol=1e-10, atol=1e-12)


def test_default_law_is_unchanged_by_the_new_options(rng):
    B, P = rng.normal(size=(3, 2)), spd(rng, 3)
    plain = mc.adaptive_law(B, P)
    explicit = mc.adaptive_law(B, P, features=None, law_form="paper", adapt_input=False)
    z, sig = rng.normal(size=12), rng.normal(size=9)
    assert plain.state_labels == explicit.state_labels
    np.testing.assert_array_equal(plain.dynamics(0, z, sig), explicit.dynamics(0, z, sig))


def test_transpose_form_is_BtB_times_faster_for_the_dc_motor():
    # The DC motor: B = [0; 16] -> the paper's s is 256 times smaller.
    B, P = np.array([[0.0], [16.0]]), np.array([[2.0, 0.5], [0.5, 1.0]])
    paper = mc.adaptive_law(B, P, K2_0=[[0.0]])
    textbook = mc.adaptive_law(B, P, K2_0=[[0.0]], law_form="transpose")
    z, sig = np.array([0.3, -0.2, 0.5]), np.array([1.0, -2.0, 0.1, 0.4, 0.7])
    np.testing.assert_allclose(textbook.dynamics(0, z, sig),
                               256.0 * paper.dynamics(0, z, sig), rtol=1e-12)


@pytest.mark.parametrize("features", [None, "bias", mc.external_features(2)])
def test_adapt_input_freezes_every_gain(rng, features):
    B, P = rng.normal(size=(2, 1)), spd(rng, 2)
    law = mc.adaptive_law(B, P, K2_0=[[0.0]], features=features, adapt_input=True)
    assert law.input_labels[-1] == "adapt"
    z = rng.normal(size=law.nstates)
    sig = rng.normal(size=law.ninputs - 1)
    on = law.dynamics(0, z, np.append(sig, 1.0))
    assert np.all(np.abs(on) > 0)
    np.testing.assert_array_equal(law.dynamics(0, z, np.append(sig, 0.0)), 0.0)
    np.testing.assert_allclose(law.dynamics(0, z, np.append(sig, 0.5)), 0.5 * on)
    # the control does not depend on the switch
    np.testing.assert_array_equal(law.output(0, z, np.append(sig, 0.0)),
                                  law.output(0, z, np.append(sig, 1.0)))


def test_sigma_modification_leaks_W_like_the_other_gains(rng):
    n, m, p, sigma = 2, 1, 1, 0.3
    B, P = rng.normal(size=(n, m)), spd(rng, n)
    law = mc.adaptive_law(B, P, K2_0=[[0.0]], features="states", gamma_w=2.0,
                          modification=mc.sigma_modification(sigma))
    K1, K2, W = rng.normal(size=(m, n)), rng.normal(size=(m, p)), rng.normal(size=(n, m))
    x, xm, r = rng.normal(size=n), rng.normal(size=n), rng.normal(size=p)
    dot, _, _ = by_formula(B, P, K1, K2, W, x, xm, r, x, np.eye(n), np.eye(p), 2 * np.eye(n))
    leak = np.concatenate([K1.ravel(), K2.ravel(), 2.0 * W.ravel()])
    got = law.dynamics(0, np.concatenate([K1.ravel(), K2.ravel(), W.ravel()]),
                       np.concatenate([x, xm, r]))
    np.testing.assert_allclose(got, dot - sigma * leak, rtol=1e-10)


@pytest.mark.skipif(not NUMBA, reason="numba not installed")
@pytest.mark.parametrize("kind", ["bias", "states", "rbf_bias", "external"])
def test_law_kernel_compiles_with_numba(rng, kind):
    feats, _, q = make_features(kind, 2, rng)
    law = mc.adaptive_law(np.array([[0.0], [3.0]]), np.eye(2), K2_0=[[0.0]],
                          features=feats, adapt_input=True)
    assert_compiled_matches(law, rng.normal(size=law.nstates),
                            rng.normal(size=law.ninputs), rtol=1e-12)


def test_custom_features_kernel_is_not_jitted():
    law = mc.adaptive_law(np.array([[0.0], [1.0]]), np.eye(2), K2_0=[[0.0]],
                          features=mc.custom_features(lambda x: [x[0]], 1))
    assert kernel_of(law).jit is False


@pytest.mark.parametrize("kwargs, exc, message", [
    (dict(features="wavelets"), ValueError, "features: expected"),
    (dict(features=3), TypeError, "features: expected"),
    (dict(features=mc.rbf(np.zeros((3, 3)), 1.0)), ValueError, "features: RBF centres have 3"),
    (dict(features="bias", W_0=np.zeros((2, 1))), ValueError, "W_0: expected shape 1x1"),
    (dict(features="states", gamma_w=np.ones((2, 2))), ValueError, "gamma_w: must be positive definite"),
    (dict(features="states", gamma_w=-1.0), ValueError, "gamma_w: must be > 0"),
    (dict(features="bias", gamma_w=np.eye(2)), ValueError, "gamma_w: expected shape 1x1"),
    (dict(gamma_w=1.0), ValueError, "gamma_w, W_0: given without features"),
    (dict(law_form="textbook"), ValueError, "law_form: expected one of"),
    (dict(adapt_input=1), TypeError, "adapt_input: expected a bool"),
])
def test_law_with_features_rejects_bad_input(kwargs, exc, message):
    with pytest.raises(exc, match=message):
        mc.adaptive_law(np.array([[0.0], [1.0]]), np.eye(2), K2_0=[[0.0]], **kwargs)


@pytest.mark.parametrize("call, exc, message", [
    (lambda: mc.rbf([[0.0, 1.0]], 0.0), ValueError, "width: must be > 0"),
    (lambda: mc.rbf([[0.0, 1.0]], -1.0), ValueError, "width: must be > 0"),
    (lambda: mc.rbf([[np.nan, 1.0]], 1.0), ValueError, "centers: has non-finite"),
    (lambda: mc.rbf([[0.0, 1.0]], 1.0, bias=1), TypeError, "bias: expected a bool"),
    (lambda: mc.external_features(0), ValueError, "q: must be > 0"),
    (lambda: mc.custom_features(3.0, 1), TypeError, "phi: expected a callable"),
    (lambda: mc.custom_features(abs, 0), ValueError, "q: must be > 0"),
])
def test_feature_factories_reject_bad_input(call, exc, message):
    with pytest.raises(exc, match=message):
        call()


def test_custom_features_of_the_wrong_size_are_rejected_at_run_time():
    law = mc.adaptive_law(np.array([[0.0], [1.0]]), np.eye(2), K2_0=[[0.0]],
                          features=mc.custom_features(lambda x: [1.0, 2.0], 3))
    with pytest.raises(ValueError, match="features: the callable must return 3"):
        law.dynamics(0, np.zeros(law.nstates), np.zeros(5))
