"""Concurrent learning (issue 9, item 2): formula, stack, convergence."""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control.kernel.jit import NUMBA
from mrac_control.examples.wing_rock import (WING_ROCK_A, WING_ROCK_W_STAR, wing_rock_loop,
                                             wing_rock_steps)
from mrac_control.blocks.concurrent import HistoryStack
from _compiled import assert_compiled_matches
from _headline import assert_as_written, written
from mrac_control.blocks.concurrent import (HistoryStack, check_concurrent,
                                            concurrent_learning)

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")


def spd(rng, k):
    M = rng.normal(size=(k, k))
    return M @ M.T + np.eye(k)


def test_derivative_adds_the_stack_term_to_the_law(rng):
    n, m, p, q = 3, 2, 1, 3
    B, P = rng.normal(size=(n, m)), spd(rng, n)
    gx, gw = spd(rng, n), spd(rng, q)
    cl = mc.concurrent_learning(5, gain=0.7, Am=-np.eye(n), Bm=np.ones((n, p)))
    feats = mc.external_features(q)
    plain = mc.adaptive_law(B, P, K2_0=np.zeros((m, p)), gamma_x=gx, gamma_r=2.0,
                            features=feats, gamma_w=gw)
    law = mc.adaptive_law(B, P, K2_0=np.zeros((m, p)), gamma_x=gx, gamma_r=2.0,
                          features=feats, gamma_w=gw, concurrent_learning=cl)
    N = n + p + q
    Phi, D = rng.normal(size=(4, N)), rng.normal(size=(4, m))
    K1, K2, W = rng.normal(size=(m, n)), rng.normal(size=(m, p)), rng.normal(size=(q, m))
    z = np.concatenate([K1.ravel(), K2.ravel(), W.ravel()])
    sig = rng.normal(size=2 * n + p + q)
    # empty stack: the plain law
    np.testing.assert_allclose(law.dynamics(0, z, sig), plain.dynamics(0, z, sig), rtol=1e-12)
    law.params["cl_stack"] = (Phi, D)
    Theta = np.hstack([K1, K2, W.T])
    Gamma = np.zeros((N, N))
    Gamma[:n, :n], Gamma[n:n + p, n:n + p], Gamma[n + p:, n + p:] = gx, 2.0 * np.eye(p), gw
    term = -0.7 * sum(np.outer(Theta @ Phi[j] - D[j], Phi[j]) for j in range(4)) @ Gamma
    want = plain.dynamics(0, z, sig) + np.concatenate(
        [term[:, :n].ravel(), term[:, n:n + p].ravel(), term[:, n + p:].T.ravel()])
    np.testing.assert_allclose(law.dynamics(0, z, sig), want, rtol=1e-10, atol=1e-12)
    np.testing.assert_array_equal(law.output(0, z, sig), plain.output(0, z, sig))


def test_adapt_switch_freezes_the_stack_term_too(rng):
    cl = mc.concurrent_learning(3, A=np.zeros((2, 2)))
    law = mc.adaptive_law(np.array([[0.0], [1.0]]), np.eye(2), K2_0=[[0.0]], features="bias",
                          adapt_input=True, concurrent_learning=cl)
    law.params["cl_stack"] = (rng.normal(size=(2, 4)), rng.normal(size=(2, 1)))
    z, sig = rng.normal(size=4), rng.normal(size=5)
    assert np.any(law.dynamics(0, z, np.append(sig, 1.0)) != 0)
    np.testing.assert_array_equal(law.dynamics(0, z, np.append(sig, 0.0)), 0.0)


@pytest.mark.skipif(not NUMBA, reason="numba not installed")
def test_concurrent_kernel_compiles_with_numba(rng):
    cl = mc.concurrent_learning(3, A=np.zeros((2, 2)))
    law = mc.adaptive_law(np.array([[0.0], [3.0]]), np.eye(2), K2_0=[[0.0]],
                          features=mc.rbf(rng.normal(size=(3, 2)), 1.0, bias=True),
                          concurrent_learning=cl)
    law.params["cl_stack"] = (rng.normal(size=(3, 7)), rng.normal(size=(3, 1)))
    assert_compiled_matches(law, rng.normal(size=law.nstates),
                            rng.normal(size=law.ninputs), rtol=1e-10)


def test_stack_selection_maximises_the_minimum_singular_value():
    stack = HistoryStack(2, 2, 1, threshold=0.0)
    assert stack.add([1.0, 0.0], [1.0]) and stack.add([1.0, 0.1], [2.0])
    assert stack.min_singular_value() == pytest.approx(
        np.linalg.svd([[1.0, 0.0], [1.0, 0.1]], compute_uv=False).min())
    # full: [0, 1] replaces the point whose swap leaves the larger sigma_min
    assert stack.add([0.0, 1.0], [3.0])
    np.testing.assert_array_equal(stack.Phi, [[1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_array_equal(stack.D, [[1.0], [3.0]])
    assert stack.min_singular_value() == pytest.approx(1.0)
    # a point that would lower sigma_min is refused
    assert not stack.add([1.0, 1.0], [0.0])
    np.testing.assert_array_equal(stack.Phi, [[1.0, 0.0], [0.0, 1.0]])


def test_stack_refuses_points_too_close_to_the_last():
    stack = HistoryStack(5, 2, 1, threshold=0.1)
    assert stack.add([1.0, 0.0], [0.0])
    assert not stack.add([1.0, 0.1], [0.0])    # 0.01 / 1.005 < 0.1
    assert stack.add([1.0, 0.5], [0.0])         # 0.25 / 1.118 >= 0.1
    assert len(stack) == 2


def test_recorded_points_carry_the_true_uncertainty():
    # d_j = B^+(xdot_j - A x_j) - u_j is W*' phi(x_j) exactly when x' is
    # the plant's: an independent check of the recorder.
    resp, _ = wing_rock_steps(horizon=4.0, size=8, sample_time=0.5)
    stack = resp.history
    assert len(stack) >= 4
    np.testing.assert_allclose(stack.D[:, 0], stack.Phi[:, 3:] @ WING_ROCK_W_STAR, atol=1e-6)
    np.testing.assert_array_equal(stack.Phi[:, :3], 0.0)


def test_concurrent_learning_reaches_W_star_where_the_plain_law_does_not():
    # measured (T = 20 s): relative error of W 1e-4 with the stack,
    # 0.58 without
    _, with_cl = wing_rock_steps(horizon=20.0)
    _, plain = wing_rock_steps(horizon=20.0, concurrent=False)
    before, after = written(r"brings the weight error from # to #")   # README.md
    assert_as_written(before, plain.relative_error["W"])
    assert_as_written(after, with_cl.relative_error["W"])
    assert with_cl.relative_error["W"] < 0.05
    assert plain.relative_error["W"] > 0.3
    assert with_cl.rms_error < plain.rms_error


def test_history_continues_or_resets():
    loop, x0, law = wing_rock_loop(True, concurrent_learning=mc.concurrent_learning(
        4, sample_time=0.5, threshold=0.0, A=WING_ROCK_A))
    t = np.linspace(0, 2.0, 21)
    first = mc.simulate(loop, t, 0.0, x0)
    assert len(first.history) == 4
    kept = first.history.Phi.copy()
    again = mc.simulate(loop, t, 0.0, x0)          # fresh stack
    np.testing.assert_array_equal(again.history.Phi, kept)
    assert again.history is not first.history
    more = mc.simulate(loop, t, 0.0, first.states[:, -1],
                       params={"cl_stack": first.history})
    assert more.history is first.history
    np.testing.assert_allclose(first.outputs, again.outputs)


@pytest.mark.parametrize("kwargs, exc, message", [
    (dict(size=0, A=np.eye(2)), ValueError, "size: must be > 0"),
    (dict(size=2.5, A=np.eye(2)), TypeError, "size: expected an integer"),
    (dict(sample_time=0.0, A=np.eye(2)), ValueError, "sample_time: must be > 0"),
    (dict(gain=-1.0, A=np.eye(2)), ValueError, "gain: must be > 0"),
    (dict(threshold=-1.0, A=np.eye(2)), ValueError, "threshold: must be >= 0"),
    (dict(), ValueError, "A, Am, Bm: give the nominal A"),
    (dict(A=np.eye(2), Am=np.eye(2), Bm=np.ones((2, 1))), ValueError, "A, Am, Bm: give A"),
])
def test_concurrent_learning_rejects_bad_input(kwargs, exc, message):
    with pytest.raises(exc, match=message):
        mc.concurrent_learning(**kwargs)


@pytest.mark.parametrize("kwargs, exc, message", [
    (dict(concurrent_learning=mc.concurrent_learning(2, A=np.eye(3))), ValueError, "A: expected shape 2x2"),
    (dict(concurrent_learning="on"), TypeError, "concurrent_learning: expected"),
    (dict(concurrent_learning=mc.concurrent_learning(2, A=np.eye(2)),
          features=mc.custom_features(lambda x: [1.0], 1)), ValueError, "concurrent_learning: not available"),
])
def test_law_rejects_bad_concurrent_learning(kwargs, exc, message):
    with pytest.raises(exc, match=message):
        mc.adaptive_law(np.array([[0.0], [1.0]]), np.eye(2), K2_0=[[0.0]], **kwargs)


def test_simulate_runs_a_concurrent_law_on_the_python_engine_only():
    loop, x0, law = wing_rock_loop(True, concurrent_learning=mc.concurrent_learning(
        4, sample_time=0.5, threshold=0.0, A=WING_ROCK_A))
    for engine in ("generated", "compiled"):
        with pytest.raises(ValueError, match="engine: the law 'mrac' records a "
                                             "concurrent-learning stack"):
            mc.simulate(loop, [0, 1], 0.0, x0, engine=engine)
    with pytest.raises(TypeError, match="params: 'cl_stack' is the stack to "
                                        "continue from"):
        mc.simulate(loop, [0, 1], 0.0, x0, params={"cl_stack": [1.0]})


def test_a_loop_without_a_stack_runs_as_any_loop():
    loop, x0, _ = wing_rock_loop(True)
    resp = mc.simulate(loop, [0.0, 0.5, 1.0], 0.0, x0)
    assert resp.history is None


# ----------------------------------------------------------------------
# Concurrent learning's settings and history stack, by hand.

def test_documented_defaults():
    spec = concurrent_learning(A=np.eye(2))
    assert (spec.size, spec.sample_time, spec.gain, spec.threshold) == (
        20, 0.1, 1.0, 0.01)
    assert spec.Am is None and spec.Bm is None


def test_check_concurrent_checks_the_model_that_was_given():
    check_concurrent(concurrent_learning(A=np.eye(2)), 2, 1)
    with pytest.raises(ValueError, match="^A: expected shape 3x3"):
        check_concurrent(concurrent_learning(A=np.eye(2)), 3, 1)
    spec = concurrent_learning(Am=-np.eye(2), Bm=np.ones((2, 1)))
    check_concurrent(spec, 2, 1)
    with pytest.raises(ValueError, match="^Am: expected shape 3x3"):
        check_concurrent(spec, 3, 1)
    with pytest.raises(ValueError, match="^Bm: expected shape 2x2"):
        check_concurrent(spec, 2, 2)
    with pytest.raises(TypeError, match="^concurrent_learning: expected"):
        check_concurrent({"size": 3}, 2, 1)
    with pytest.raises(ValueError, match="^A, Am, Bm: give A"):
        concurrent_learning(A=np.eye(2), Am=-np.eye(2))
    with pytest.raises(ValueError, match="^A, Am, Bm: give the nominal A"):
        concurrent_learning(Am=-np.eye(2))


def test_stack_novelty_threshold_and_replacement():
    stack = HistoryStack(2, 2, 1, threshold=0.5)
    assert not stack.add([0.0, 0.0], [1.0])              # zero regressor
    assert stack.add([1.0, 0.0], [1.0])
    # |dphi|^2 / |phi| = 0.25 / 1.118 < 0.5: not novel
    assert not stack.add([1.0, 0.5], [2.0])
    # exactly on the threshold: |[-1, 1]|^2 / |[0, 1]| = 2 -- accepted
    stack = HistoryStack(3, 2, 1, threshold=2.0)
    assert stack.add([1.0, 0.0], [1.0]) and stack.add([0.0, 1.0], [2.0])
    assert not stack.add([0.0, 1.9], [2.0])     # 0.81 / 1.9 < 2
    stack = HistoryStack(2, 2, 1)
    assert stack.add([1.0, 0.0], [1.0]) and stack.add([1.0, 0.1], [2.0])
    # full: [0, 1] replaces the row whose removal leaves the larger
    # smallest singular value (the second, nearly parallel to the first)
    assert stack.add([0.0, 1.0], [3.0])
    np.testing.assert_array_equal(stack.Phi, [[1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_array_equal(stack.D, [[1.0], [3.0]])
    # nothing beats the identity's smallest singular value 1
    assert not stack.add([1.0, 1.0], [4.0])
    Phi, D = stack.as_param()
    Phi[0, 0] = 9.0
    assert stack.Phi[0, 0] == 1.0
