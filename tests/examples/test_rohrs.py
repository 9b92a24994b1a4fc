"""The Rohrs counterexample (issue 4, item 2).

Reference numbers are derived by hand: the Routh array of the
frozen-gain loop, the classical law's derivative, the transfer
functions. The long runs use rtol = 1e-4, which one test shows gives the
same divergence time as a tight tolerance.
"""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import initial_state
from mrac_control.sim.guards import DivergenceError
from mrac_control.examples import rohrs
from mrac_control.examples import (rohrs_gains, rohrs_law, rohrs_loop,
                                   rohrs_summary, simulate_rohrs,
                                   stability_interval)
from mrac_control.examples.rohrs import rohrs_plant, rohrs_reference_model

FAST = {"rtol": 1e-4, "atol": 1e-8, "output_spacing": 0.05}
#: simulate_rohrs's own guards, flagging
FLAG = mc.Guards(gain_bound=100.0, bounds={"y": 100.0}, on_divergence="flag")

# Frozen k_y: (s+1)(s^2+30s+229) - 458 k_y = s^3 + 31 s^2 + 259 s
# + 229 - 458 k_y. Routh: stable iff 229 - 458 k_y > 0 and
# 31 * 259 > 229 - 458 k_y, i.e. -7800/458 < k_y < 1/2; at the lower end
# the poles are at +-j sqrt(259).
KY_MIN, KY_MAX, W180 = -7800 / 458, 0.5, np.sqrt(259)


def test_law_is_the_classical_rohrs_law(rng):
    law = rohrs_law()
    np.testing.assert_array_equal(initial_state(law), [0.65, 1.14])
    for _ in range(10):
        ky, kr, y, ym, r = rng.normal(size=5)
        gains = np.array([-ky, kr])          # K1 = -ky, K2 = kr
        signals = np.array([y, ym, r])
        e = y - ym
        dK1, dK2 = law.dynamics(0.0, gains, signals)
        assert -dK1 == pytest.approx(-e * y, abs=1e-12)     # ky' = -e y
        assert dK2 == pytest.approx(-e * r, abs=1e-12)      # kr' = -e r
        u = law.output(0.0, gains, signals)[0]
        assert u == pytest.approx(ky * y + kr * r, abs=1e-12)


def test_plant_and_reference_model_transfer_functions():
    plant, ref = rohrs_plant(), rohrs_reference_model()
    for s in (0.0, 1j, 3.0 + 16.1j, 50j):
        want = 2 / (s + 1) * 229 / (s ** 2 + 30 * s + 229)
        got = plant.C @ np.linalg.solve(s * np.eye(3) - plant.A, plant.B)
        assert complex(got[0, 0]) == pytest.approx(want, rel=1e-10)
        got = ref.C @ np.linalg.solve(s * np.eye(1) - ref.A, ref.B)
        assert complex(got[0, 0]) == pytest.approx(3 / (s + 3), rel=1e-12)


def test_stability_interval_matches_routh():
    ky_min, ky_max, omega = stability_interval()
    assert ky_min == pytest.approx(KY_MIN, rel=1e-6)
    assert ky_max == pytest.approx(KY_MAX, rel=1e-9)
    assert omega == pytest.approx(W180, rel=1e-6)


def test_unmodified_law_drifts_then_diverges_and_is_reported():
    with pytest.raises(DivergenceError) as info:
        simulate_rohrs(60.0, **FAST)
    err = info.value
    assert err.signal == "mrac_K1[0,0]" and err.bound == 100.0
    assert 18.0 < err.time < 25.0
    ky, kr = rohrs_gains(err.response)
    t = err.response.time
    y = err.response.outputs[0]
    # the drift: k_y decreases and crosses the frozen-gain limit first
    crossing = t[np.argmax(ky < KY_MIN)]
    assert 15.0 < crossing < err.time
    assert ky[t <= 10.0].min() > -3.0
    # the burst: |y| stays moderate while the loop is stable, then grows
    assert np.abs(y[t < crossing - 2.0]).max() < 5.0
    assert np.abs(y).max() > 10.0


def test_divergence_time_does_not_depend_on_the_tolerance():
    loose = simulate_rohrs(23.0, guards=FLAG, **FAST)
    tight = simulate_rohrs(23.0, guards=FLAG, rtol=1e-6, atol=1e-9,
                           output_spacing=0.05)
    assert loose.diverged and tight.diverged
    assert loose.divergence.time == pytest.approx(tight.divergence.time,
                                                  abs=0.05)


@pytest.mark.parametrize("modification", [mc.sigma_modification(0.2),
                                          mc.e_modification(1.0)])
def test_sigma_and_e_modification_stay_bounded_over_100_s(modification):
    response = simulate_rohrs(100.0, modification, **FAST)
    assert not response.diverged and response.time[-1] == 100.0
    ky, kr = rohrs_gains(response)
    y = response.outputs[0]
    t = response.time
    # bounded far inside the frozen-gain stability interval
    assert np.abs(ky).max() < 0.2 * abs(KY_MIN)
    assert np.abs(kr).max() < 2.0
    assert np.abs(y).max() < 1.0
    # and not drifting: the last 50 s look like the 50 s before
    for k in (ky, kr):
        late, early = k[t >= 50.0], k[(t >= 25.0) & (t < 50.0)]
        assert np.abs(late).max() <= np.abs(early).max() + 0.05


def test_sigma_too_small_does_not_prevent_the_burst():
    response = simulate_rohrs(60.0, mc.sigma_modification(0.05), guards=FLAG, **FAST)
    assert response.diverged and response.divergence.time > 25.0


def test_projection_keeps_gains_in_the_bound_at_every_sample():
    bound = 5.0
    response = simulate_rohrs(100.0, mc.projection(bound), **FAST)
    ky, kr = rohrs_gains(response)
    norm = np.hypot(ky, kr)
    assert norm.max() <= bound * (1 + 1e-6)
    assert norm.max() > bound / np.sqrt(1.1)      # the projection acted
    assert not response.diverged and np.abs(response.outputs[0]).max() < 2.0


def test_projection_beyond_the_stability_limit_bounds_gains_not_output():
    bound = 25.0
    response = simulate_rohrs(60.0, mc.projection(bound), guards=FLAG,
                              **FAST)
    ky, kr = rohrs_gains(response)
    # exact arithmetic keeps the norm <= bound; with |y| near 100 the
    # solver's relative error (rtol = 1e-4) shows as an overshoot of
    # that order, which the projection's (1 - f) term pulls back
    assert np.hypot(ky, kr).max() <= bound * (1 + 1e-3)
    assert response.diverged and response.divergence.signal == "y"
    assert ky[-1] < KY_MIN            # gains in bound, loop unstable


def test_wide_dead_zone_switches_adaptation_off():
    # |e| never reaches 0.7 here, so the gains never move
    response = simulate_rohrs(30.0, mc.dead_zone(0.7), **FAST)
    ky, kr = rohrs_gains(response)
    np.testing.assert_allclose(ky, -0.65, atol=1e-12)
    np.testing.assert_allclose(kr, 1.14, atol=1e-12)
    e = response.outputs[0] - response.outputs[1]
    assert np.abs(e).max() < 0.7


def test_summary_and_loop_signals():
    loop, x0 = rohrs_loop()
    assert loop.ninputs == 0
    assert list(loop.output_labels) == ["y", "ym", "u", "r"]
    assert "mrac_K1[0,0]" in loop.state_labels
    response = simulate_rohrs(1.0, **FAST)
    np.testing.assert_allclose(response.outputs[3],
                               rohrs.rohrs_reference(response.time))
    summary = rohrs_summary(response, name="plain")
    assert summary["name"] == "plain" and not summary["diverged"]
    # from the law's states, k_y = -K1 and k_r = K2 (eq. 22's signs)
    labels = list(response.state_labels)
    K1 = response.states[labels.index("mrac_K1[0,0]")]
    K2 = response.states[labels.index("mrac_K2[0,0]")]
    assert K1[0] == pytest.approx(0.65) and K2[0] == pytest.approx(1.14)
    assert summary["peak_ky"] == pytest.approx(np.abs(K1).max())
    assert summary["final_ky"] == pytest.approx(-K1[-1])
    assert summary["final_kr"] == pytest.approx(K2[-1])
    e = response.outputs[0] - response.outputs[1]   # 1 s: all in the tail
    assert summary["rms_e_last"] == pytest.approx(np.sqrt(np.mean(e ** 2)))


# ----------------------------------------------------------------------
# Rohrs' plant against its transfer function 2/(s+1) * 229/(s^2+30s+229).

def test_rohrs_plant_gain_and_poles():
    plant = rohrs_plant()
    assert plant.input_labels == ["u"] and plant.output_labels == ["y"]
    assert plant.name == "plant"
    np.testing.assert_allclose(plant.dcgain(), 2.0, rtol=1e-12)
    np.testing.assert_allclose(sorted(np.linalg.eigvals(plant.A), key=np.imag),
                               [-15 - 2j, -1, -15 + 2j], atol=1e-9)
    # the high-frequency gain: s^3 G(s) -> 2 * 229 = 458
    s = 1e4j
    G = (plant.C @ np.linalg.solve(s * np.eye(3) - plant.A, plant.B))[0, 0]
    np.testing.assert_allclose(abs(G) * 1e12, 458.0, rtol=1e-2)
