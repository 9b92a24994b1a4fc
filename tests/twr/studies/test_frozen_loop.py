"""The sample-time study's loop test: constructed loops with known radii.

Every expected radius here is a closed form or the roots of a
characteristic polynomial written out by hand, not the code's output.
"""

import math

import control as ct
import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.studies._frozen import (FrozenLoop, frozen_loop_matrix,
                                             predicted_gains, spectral_radius)
from mrac_control.twr.studies.sample_time import _decision

EMPTY = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)))


def static(k):
    """u = -k v, no controller state."""
    return (*EMPTY, [[-k]])


def radius(A, B, Ts, controller, delays=0.0):
    return spectral_radius(frozen_loop_matrix(A, B, Ts, controller, delays))


@pytest.mark.parametrize("k, Ts", [(7.0, 0.1), (19.9, 0.1), (20.1, 0.1)])
def test_integrator_without_delay(k, Ts):
    # x[k+1] = (1 - k Ts) x[k]: stable iff k Ts < 2
    assert radius([[0.0]], [[1.0]], Ts, static(k)) == pytest.approx(
        abs(1 - k * Ts), rel=1e-12)


def test_first_order_plant_held_exactly():
    a, b, k, Ts = 2.0, 3.0, 5.0, 0.3
    phi = math.exp(-a * Ts)
    gamma = b * (1 - phi) / a
    assert radius([[-a]], [[b]], Ts, static(k)) == pytest.approx(
        abs(phi - gamma * k), rel=1e-12)


@pytest.mark.parametrize("k", [3.0, 9.99, 10.0, 12.0])
def test_integrator_one_sample_late(k):
    # u[k] = -k x[k-1]: z^2 - z + k Ts = 0, complex roots |z| = sqrt(k Ts)
    # for k Ts > 1/4, so the loop is on |z| = 1 exactly at k Ts = 1
    Ts = 0.1
    assert radius([[0.0]], [[1.0]], Ts, static(k), 1.0) == pytest.approx(
        math.sqrt(k * Ts), rel=1e-12)


def test_integrator_half_a_sample_late():
    # v[k] = x(t_k - Ts/2) = x[k-1] + (Ts/2) u[k-1]; with a = k Ts:
    # (z - 1)(z + a/2) + a = 0, i.e. z^2 + (a/2 - 1) z + a/2 = 0
    k, Ts = 7.0, 0.1
    a = k * Ts
    expected = max(abs(np.roots([1.0, a / 2 - 1, a / 2])))
    assert radius([[0.0]], [[1.0]], Ts, static(k), 0.5) == pytest.approx(
        expected, rel=1e-12)


def test_integrator_two_and_a_half_samples_late():
    # v[k] = x[k-3] + (Ts/2) u[k-3]; x[k+1] = x[k] + Ts u[k]:
    # z^3 (z - 1) = -a (z^-... ) -> (z - 1)(z^3 + a/2) + a = 0
    k, Ts = 2.0, 0.1
    a = k * Ts
    expected = max(abs(np.roots([1.0, -1.0, 0.0, a / 2, -a / 2 + a])))
    assert radius([[0.0]], [[1.0]], Ts, static(k), 2.5) == pytest.approx(
        expected, rel=1e-10)


def test_a_controller_with_a_state():
    # integral action on an integrator: z+ = z + x, u = -kp x - ki z:
    # (lam - 1 + kp Ts)(lam - 1) + ki Ts = 0
    kp, ki, Ts = 4.0, 3.0, 0.1
    ctrl = ([[1.0]], [[1.0]], [[-ki]], [[-kp]])
    expected = max(abs(np.roots([1.0, kp * Ts - 2, 1 - kp * Ts + ki * Ts])))
    assert radius([[0.0]], [[1.0]], Ts, ctrl) == pytest.approx(
        expected, rel=1e-12)


def test_each_measured_state_its_own_delay():
    # two decoupled integrators, the first read one sample late, the
    # second on time: the radius is the worse of the two scalar loops
    k1, k2, Ts = 8.0, 5.0, 0.1
    ctrl = (*(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((2, 0))),
            -np.diag([k1, k2]))
    got = radius(np.zeros((2, 2)), np.eye(2), Ts, ctrl, [1.0, 0.0])
    assert got == pytest.approx(max(math.sqrt(k1 * Ts), abs(1 - k2 * Ts)),
                                rel=1e-12)


def test_predicted_gains_end_a_geometric_approach_exactly():
    # K[n] = K_inf - c rho^(2n): the window's change continued as the
    # geometric series reaches K_inf
    rho, W = 0.97, 12
    n = np.arange(40)
    K_inf = np.array([[8.5], [-0.3]])
    c = np.array([[2.0], [-1.0]])
    gains = K_inf - c * rho ** (2 * n)
    got = predicted_gains(gains[:, -W - 1:], rho, W)
    np.testing.assert_allclose(got, K_inf[:, 0], rtol=1e-12)


def test_predicted_gains_of_an_unstable_loop_run_away():
    gains = np.array([[1.0, 1.5], [2.0, 2.0], [0.0, -1.0]])
    got = predicted_gains(gains, 1.0, 1)
    assert got[0] == math.inf and got[1] == 2.0 and got[2] == -math.inf


@pytest.mark.parametrize("settled, rho, rho_next, expected", [
    (False, 0.5, 0.5, False),
    (True, 0.5, 0.9, True),
    (True, 0.999999, 0.999999, True),
    (True, 1.0, 1.0, False),          # on |z| = 1: not converged
    (True, 0.9, 1.0, False),          # stable now, not once the gains move
    (True, 0.9, math.inf, False),
    (True, math.nan, math.nan, True),  # not checked: the response decides
    (False, math.nan, math.nan, False),
])
def test_decision(settled, rho, rho_next, expected):
    assert _decision(settled, rho, rho_next) is expected


def _discrete(Ts):
    sc = twr.paper_scenario()
    return sc, ct.sample_system(twr.linearized_plant(*sc.operating_point()),
                                Ts)


def test_frozen_loop_of_lqr_is_its_sampled_linearisation():
    Ts = 0.5
    sc, d = _discrete(Ts)
    K = twr.controller_blocks("lqr", sc).blocks[0].params["K"]
    frozen = FrozenLoop(sc, Ts, "lqr", None, 0.0, sc.horizon)
    z = np.zeros(frozen.system.nstates)
    assert frozen.radius(z) == pytest.approx(
        max(abs(np.linalg.eigvals(d.A - d.B @ K))), rel=1e-6)
    # one sample late: (x[k+1], x[k]) = [[Ad, -Bd K], [I, 0]] (x[k], x[k-1])
    frozen = FrozenLoop(sc, Ts, "lqr", None, 1.0, sc.horizon)
    M = np.block([[d.A, -d.B @ K], [np.eye(3), np.zeros((3, 3))]])
    assert frozen.radius(z) == pytest.approx(max(abs(np.linalg.eigvals(M))),
                                             rel=1e-6)


@pytest.mark.parametrize("k00, stable", [(8.5, True), (9.3, False)])
def test_frozen_loop_of_the_mrac_reads_its_gains(k00, stable):
    # the law's u = -K1 x with K1 held; the reference model's own poles
    # exp(-10 Ts), exp(-2 Ts), exp(-50 Ts) are < 1 and do not count
    Ts = 0.222
    sc, d = _discrete(Ts)
    frozen = FrozenLoop(sc, Ts, "mrac", None, 0.0, sc.horizon)
    K1 = np.array([[k00, 0.75, 0.08], [0.0, 1.0, 0.7]])
    z = np.zeros(frozen.system.nstates)
    labels = list(frozen.system.state_labels)
    for j in range(2):
        for i in range(3):
            z[labels.index(f"mrac_K1[{j},{i}]")] = K1[j, i]
    expected = max(abs(np.linalg.eigvals(d.A - d.B @ K1)))
    assert frozen.radius(z) == pytest.approx(expected, rel=1e-6)
    assert bool(expected < 1) == stable


def test_the_study_sees_the_slow_divergence_at_30_s():
    # at 0.225 s the run ends in its band at 30 s (it diverges at ~47 s),
    # but its K1[0,0] has passed 2/Ts = 8.89: the loop test fails it
    study = twr.studies.sample_time_study(
        controllers=["mrac"], sample_times=[0.2215, 0.222, 0.225], horizon=30.0)
    rows = study.table.set_index("sample_time")
    assert not rows.loc[0.225, "diverged"]
    assert rows.loc[0.225, "final_window_error"] < 0.05
    assert rows.loc[0.225, "frozen_radius"] > 1
    assert not rows.loc[0.222, "converged"]
    assert rows.loc[0.2215, "converged"]
    assert study.limits["mrac"] == 0.2215
    assert "frozen-gain" in study.criterion
    cells = [c.strip() for c in study.markdown().splitlines()[-1].split("|")]
    assert cells[1:3] == ["mrac", "0.2215"]
    float(cells[3])                            # converged: its IAE
    assert cells[4:6] == ["unstable", "unstable"]
