"""Sampled laws: a gain-dependent rate under both rules, the dispatch.

The trapezoidal rule's two half steps checked where the rate depends on
the gains (sigma modification: there the rule is not the Tustin
integrator, and a rule that reuses one rate would pass the paper-law
test); `discretize` on each kind of block; the documented defaults.
"""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control.blocks.discrete import discretize, sample_static
from mrac_control.blocks.discrete import DISCRETIZATIONS
from mrac_control.blocks.gain_packing import pack_gains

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
