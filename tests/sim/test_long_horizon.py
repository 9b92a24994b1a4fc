"""Long horizon: the TWR with measurement noise for 600 s.

The paper's circle (constant u_b, r_b: no input interpolation for the
solver to follow) with position noise of 5 cm and heading noise of
0.025 rad, sampled at 2 Hz (a GPS-like fix) and joined smoothly. Output
every 1 s. The slowest test of the suite (two 600 s runs).

With r = 0 and x_m(0) = 0 the reference model stays at rest, so e = x
(the measured posture error) and, with the paper's diagonal P =
diag(5, 2.5, 0.1), the law's first gain obeys K1[0,0]' = 5 x_e^2 >= 0:
every bit of noise pushes it up. That is the parameter drift the robust
modifications are for.
"""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import gain_trajectories
from mrac_control.twr.metrics import tracking_error_stats
from mrac_control.twr import RobotOptions, paper_scenario, simulate

T = 600.0
NOISE = RobotOptions(noise_std=(0.05, 0.05, 0.025), noise_spacing=0.5,
                     noise_seed=2026)
# rtol 1e-5: the drift per noise sample (~3e-3 in K1[0,0]) must be well
# above the solver's error per step, or K1[0,0] would not come out
# monotone (at rtol 1e-3 it visibly decreases).
SOLVER = {"rtol": 1e-5, "atol": 1e-8}


def run(**law_options):
    scenario = paper_scenario().replace(robot=NOISE, output_spacing=1.0, horizon=T,
                                        **law_options)
    resp = simulate(scenario, **SOLVER)
    K1, K2 = gain_trajectories(resp)
    return resp, K1


@pytest.fixture(scope="module")
def unmodified():
    return run()


def test_without_modification_the_gain_drifts(unmodified):
    resp, K1 = unmodified
    k00 = K1[0, 0]
    # a theorem of the law: K1[0,0] never decreases
    assert np.all(np.diff(k00) >= -1e-6)
    # and under noise it keeps rising in the second half, long after the
    # tracking error has settled (noise-free it would move by
    # 5 * 300 s * (1 mm)^2 ~ 1e-3)
    half = resp.time >= T / 2
    drift = k00[-1] - k00[half][0]
    assert drift > 0.3
    assert tracking_error_stats(resp, T / 2)["rms"] < 0.1


def test_with_sigma_modification_the_gains_stay_bounded(unmodified):
    sigma, noise = 0.05, NOISE.noise_std[0]
    resp, K1 = run(law_options={"modification": mc.sigma_modification(sigma)})
    _, K1_plain = unmodified
    half = resp.time >= T / 2
    assert np.all(np.isfinite(K1))
    # no drift: over the second half K1[0,0] moves by less than a fifth
    # of the unmodified drift, and the gains never again reach the size
    # they had in the initial transient (the unmodified ones do: they
    # only grow)
    plain_drift = K1_plain[0, 0, -1] - K1_plain[0, 0, half][0]
    assert abs(K1[0, 0, -1] - K1[0, 0, half][0]) < 0.2 * plain_drift
    norm = np.linalg.norm(K1, axis=(0, 1))
    assert norm[half].max() < norm[~half].max()
    plain_norm = np.linalg.norm(K1_plain, axis=(0, 1))
    assert plain_norm[half].max() > plain_norm[~half].max()
    # the level the leak settles at: K1[0,0]' = 5 x_e^2 - sigma K1[0,0],
    # so on average K1[0,0] = 5 <x_e^2> / sigma, and the measured x_e is
    # the true error plus the noise (the loop makes the two
    # anti-correlated, so their variances add at most)
    e_rms = tracking_error_stats(resp, T / 2)["rms"]
    assert K1[0, 0, half].mean() < 5 * (noise ** 2 + e_rms ** 2) / sigma
    assert e_rms < 0.1
