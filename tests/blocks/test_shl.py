"""Single-hidden-layer network features (Lewis et al. 1996): both layers."""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control.kernel.jit import NUMBA
from mrac_control.examples.wing_rock import wing_rock
from _compiled import assert_compiled_matches


def spd(rng, k):
    M = rng.normal(size=(k, k))
    return M @ M.T + np.eye(k)


def by_formula(B, P, K1, K2, W, V, x, xm, r, gx, gr, gw, gv, kappa, form):
    e = x - xm
    s = B.T @ P @ e if form == "transpose" else np.linalg.solve(B.T @ B, B.T @ P @ e)
    xbar = np.append(1.0, x)
    z = V.T @ xbar
    sig = 1 / (1 + np.exp(-z))
    sbar = np.append(1.0, sig)
    jac = np.vstack([np.zeros(len(z)), np.diag(sig * (1 - sig))])    # (h+1, h)
    ne = np.linalg.norm(e)
    Wdot = gw @ (np.outer(sbar - jac @ z, s) - kappa * ne * W)
    Vdot = gv * (np.outer(xbar, s) @ W.T @ jac - kappa * ne * V)
    dot = np.concatenate([(np.outer(s, x) @ gx).ravel(), (-np.outer(s, r) @ gr).ravel(),
                          Wdot.ravel(), Vdot.ravel()])
    u_ad = W.T @ sbar
    return dot, np.concatenate([-K1 @ x + K2 @ r - u_ad, u_ad])


@pytest.mark.parametrize("form", ["paper", "transpose"])
@pytest.mark.parametrize("kappa", [0.0, 0.3])
def test_both_layers_match_the_formula(rng, form, kappa):
    n, m, p, h = 3, 2, 1, 4
    B, P, gx, gw = rng.normal(size=(n, m)), spd(rng, n), spd(rng, n), spd(rng, h + 1)
    law = mc.adaptive_law(B, P, K2_0=np.zeros((m, p)), gamma_x=gx, gamma_r=0.5,
                          features=mc.shl(h, gamma_v=1.7, kappa=kappa), gamma_w=gw,
                          law_form=form)
    assert law.state_labels[-(n + 1) * h:] == [f"V[{i},{k}]" for i in range(n + 1) for k in range(h)]
    for _ in range(3):
        K1, K2 = rng.normal(size=(m, n)), rng.normal(size=(m, p))
        W, V = rng.normal(size=(h + 1, m)), rng.normal(size=(n + 1, h))
        x, xm, r = rng.normal(size=n), rng.normal(size=n), rng.normal(size=p)
        z = np.concatenate([K1.ravel(), K2.ravel(), W.ravel(), V.ravel()])
        sig = np.concatenate([x, xm, r])
        dot, out = by_formula(B, P, K1, K2, W, V, x, xm, r, gx, 0.5 * np.eye(p), gw, 1.7, kappa, form)
        np.testing.assert_allclose(law.dynamics(0, z, sig), dot, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(law.output(0, z, sig), out, rtol=1e-10, atol=1e-12)


def test_default_V0_is_seeded_and_V0_can_be_given(rng):
    B = np.array([[0.0], [1.0]])
    a = mc.adaptive_law(B, np.eye(2), K2_0=[[0.0]], features=mc.shl(3))
    b = mc.adaptive_law(B, np.eye(2), K2_0=[[0.0]], features=mc.shl(3))
    np.testing.assert_array_equal(mc.initial_state(a), mc.initial_state(b))
    V0 = rng.normal(size=(3, 3))
    c = mc.adaptive_law(B, np.eye(2), K2_0=[[0.0]], features=mc.shl(3, V_0=V0))
    np.testing.assert_array_equal(mc.initial_state(c)[-9:], V0.ravel())


def test_adapt_switch_freezes_both_layers(rng):
    law = mc.adaptive_law(np.array([[0.0], [1.0]]), np.eye(2), K2_0=[[0.0]],
                          features=mc.shl(2, kappa=0.1), adapt_input=True)
    z, sig = rng.normal(size=law.nstates), rng.normal(size=5)
    assert np.all(law.dynamics(0, z, np.append(sig, 1.0))[-6:] != 0)
    np.testing.assert_array_equal(law.dynamics(0, z, np.append(sig, 0.0)), 0.0)


@pytest.mark.skipif(not NUMBA, reason="numba not installed")
def test_shl_kernel_compiles_with_numba(rng):
    law = mc.adaptive_law(np.array([[0.0], [3.0]]), np.eye(2), K2_0=[[0.0]],
                          features=mc.shl(3, kappa=0.2))
    assert_compiled_matches(law, rng.normal(size=law.nstates),
                            rng.normal(size=law.ninputs), rtol=1e-10)


def test_network_cancels_most_of_the_wing_rock_uncertainty():
    # measured: RMS of x - xm over 20-40 s 0.049 with shl(8), 0.517
    # with no features (0.040 with the six true features)
    _, net = wing_rock(features=mc.shl(8))
    _, none = wing_rock(features=False)
    assert net.rms_error < 0.2 * none.rms_error


@pytest.mark.parametrize("call, exc, message", [
    (lambda: mc.shl(0), ValueError, "n_hidden: must be > 0"),
    (lambda: mc.shl(2, gamma_v=0.0), ValueError, "gamma_v: must be > 0"),
    (lambda: mc.shl(2, kappa=-1.0), ValueError, "kappa: must be >= 0"),
    (lambda: mc.adaptive_law(np.array([[0.0], [1.0]]), np.eye(2), K2_0=[[0.0]],
                             features=mc.shl(2, V_0=np.zeros((2, 2)))), ValueError, "V_0: expected shape 3x2"),
    (lambda: mc.adaptive_law(np.array([[0.0], [1.0]]), np.eye(2), K2_0=[[0.0]], features=mc.shl(2),
                             concurrent_learning=mc.concurrent_learning(2, A=np.eye(2))),
     ValueError, "concurrent_learning: not available with shl"),
])
def test_shl_rejects_bad_input(call, exc, message):
    with pytest.raises(exc, match=message):
        call()
