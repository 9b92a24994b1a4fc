"""The wing-rock benchmark (issue 9, item 6) against a hand-written ODE."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from _headline import assert_as_written, written

from mrac_control.examples import wing_rock
from mrac_control.examples.wing_rock import WING_ROCK_W_STAR
from mrac_control.examples.wing_rock import (WING_ROCK_LEVELS, WING_ROCK_STEP,
                                             wing_rock_steps_reference)

AM = np.array([[0.0, 1.0], [-4.0, -2.0]])
BM = np.array([0.0, 4.0])


def phi(th, p):
    return np.array([1.0, th, p, abs(th) * p, abs(p) * p, th ** 3])


def reference_run(horizon, features):
    """The benchmark's loop typed out from the issue's text."""
    P = np.array([[1.5, 0.125], [0.125, 0.3125]])   # Am'P + P Am = -I by hand
    s_gain = np.array([0.0, 3.0]) @ P / 9.0         # (B'B)^-1 B'P

    def rhs(t, z):
        x, xm, K1, K2, W = z[0:2], z[2:4], z[4:6], z[6], z[7:13]
        r = 0.3 * np.sin(0.4 * t) + 0.2 * np.sin(1.1 * t)
        f = phi(*x)
        u = -K1 @ x + K2 * r - (W @ f if features else 0.0)
        s = s_gain @ (x - xm)
        dx = [x[1], 3.0 * (u + WING_ROCK_W_STAR @ f)]
        dxm = AM @ xm + BM * r
        dW = 10.0 * f * s if features else np.zeros(6)
        return np.concatenate([dx, dxm, s * x, [-s * r], dW])

    z0 = np.concatenate([[0.2, 0.0, 0.0, 0.0, 4 / 3, 2 / 3, 4 / 3], np.zeros(6)])
    t = np.linspace(0, horizon, int(horizon / 0.01) + 1)
    return solve_ivp(rhs, (0, horizon), z0, t_eval=t, rtol=1e-9, atol=1e-11)


def test_P_typed_in_the_reference_solves_the_lyapunov_equation():
    P = np.array([[1.5, 0.125], [0.125, 0.3125]])
    np.testing.assert_allclose(AM.T @ P + P @ AM, -np.eye(2), atol=1e-14)


@pytest.mark.parametrize("features", [True, False])
def test_wing_rock_matches_the_hand_written_loop(features):
    resp, _ = wing_rock(horizon=10.0, features=features, rtol=1e-9, atol=1e-11)
    ref = reference_run(10.0, features)
    for row, name in enumerate(["theta", "p", "xm[0]", "xm[1]"]):
        np.testing.assert_allclose(resp.outputs[name], ref.y[row], atol=2e-6)
    if features:
        W = np.array([resp.states[resp.state_labels.index(f"mrac_W[{k},0]")] for k in range(6)])
        np.testing.assert_allclose(W, ref.y[7:13], atol=2e-6)


def test_features_make_the_tracking_error_far_smaller():
    with_w, s_with = wing_rock()
    without, s_without = wing_rock(features=False)
    assert s_with.window == (20.0, 40.0)
    # measured: 0.0399 with features, 0.517 without (13x), as README.md says
    without_w, with_features = written(r"cut the RMS error from # to #")
    assert_as_written(with_features, s_with.rms_error)
    assert_as_written(without_w, s_without.rms_error)
    assert s_with.rms_error < 0.1 * s_without.rms_error
    assert s_without.rms_error > 0.3
    assert set(["theta", "p", "xm[0]", "xm[1]"]) <= set(with_w.output_labels)
    assert s_with.final["W"].shape == (6,)
    # the bias weight is identified even without persistent excitation
    assert abs(s_with.final["W"][0] - 0.8) < 0.05
    assert "W" not in s_without.final


@pytest.mark.parametrize("kwargs, exc, message", [
    (dict(horizon=-1.0), ValueError, "horizon: must be > 0"),
    (dict(features="yes"), TypeError, "features: expected a bool"),
    (dict(gamma_w=-1.0), ValueError, "gamma_w: must be > 0"),
    (dict(reference=3.0), TypeError, "reference: expected a function"),
])
def test_wing_rock_rejects_bad_input(kwargs, exc, message):
    with pytest.raises(exc, match=message):
        wing_rock(**kwargs)


def test_reference_blocks_are_the_stated_functions():
    from mrac_control.examples._sources import sine_source, step_source
    from mrac_control.examples.wing_rock import (WING_ROCK_LEVELS, WING_ROCK_STEP,
                                                 wing_rock_reference, wing_rock_steps_reference)
    sines = sine_source([[0.3, 0.2]], [[0.4, 1.1]])
    steps = step_source(WING_ROCK_STEP, WING_ROCK_LEVELS)
    square = sine_source([[1.0], [2.0]], [[0.5], [0.3]], [[0.0], [np.pi / 2]], square=True,
                         outputs=["a", "b"])
    for t in np.linspace(0.0, 60.0, 37):
        assert sines.output(t, [], [])[0] == pytest.approx(wing_rock_reference(t), abs=1e-14)
        assert steps.output(t, [], [])[0] == wing_rock_steps_reference(t)
        np.testing.assert_allclose(square.output(t, [], []),
                                   [np.sign(np.sin(0.5 * t)), 2 * np.sign(np.cos(0.3 * t))])


def test_source_rejects_bad_input():
    from mrac_control.examples._sources import sine_source, step_source
    with pytest.raises(ValueError, match="frequencies: expected shape 1x2"):
        sine_source([[1.0, 2.0]], [[1.0]])
    with pytest.raises(ValueError, match="outputs: expected 1 names"):
        sine_source([[1.0]], [[1.0]], outputs=["a", "b"])
    with pytest.raises(ValueError, match="period: must be > 0"):
        step_source(0.0, [1.0])


# ----------------------------------------------------------------------
# The wing-rock step reference: a new level every 5 s, as documented.

def test_step_reference_changes_every_five_seconds_and_repeats():
    assert WING_ROCK_STEP == 5.0
    assert WING_ROCK_LEVELS == (0.0, 0.6, -0.4, 1.0, -0.8, 0.3, -1.0, 0.8)
    assert wing_rock_steps_reference(4.999) == 0.0
    assert wing_rock_steps_reference(5.0) == 0.6
    assert wing_rock_steps_reference(12.0) == -0.4
    assert wing_rock_steps_reference(39.9) == 0.8
    assert wing_rock_steps_reference(40.0) == 0.0          # period 40 s


def test_the_summary_reads_the_final_W_of_the_six_feature_law():
    response, summary = wing_rock(horizon=0.2, output_spacing=0.05)
    labels = list(response.state_labels)
    W = np.array([response.states[labels.index(f"mrac_W[{k},0]")][-1]
                  for k in range(6)])
    np.testing.assert_array_equal(summary.final["W"], W)
    np.testing.assert_array_equal(summary.true["W"], WING_ROCK_W_STAR)
    assert set(summary.final) == {"W"}
