"""The peers' benchmark (benchmarks/peers.py): its loop and its smoke mode.

The peers' right-hand side (benchmarks/peers_loop.py) is written from
the paper's equations, apart from the package; here it is checked once
against numbers worked out by hand, and the smoke mode (N = 2, T = 2 s)
checks that every installed peer agrees with the package's batch. The
smoke test needs the ``bench`` extra (jax, diffrax) and is skipped
without it. Timings are not checked.
"""

import importlib
import pathlib
import sys

import numpy as np
import pytest

from mrac_control import twr

BENCHMARKS = pathlib.Path(__file__).resolve().parents[2] / "benchmarks"


def _benchmark(name):
    if str(BENCHMARKS) not in sys.path:
        sys.path.insert(0, str(BENCHMARKS))
    return importlib.import_module(name)


def test_peer_loop_at_the_paper_start_matches_a_hand_computation():
    loop = _benchmark("peers_loop")
    scenario = twr.paper_scenario()
    z0 = loop.initial_states(scenario, [scenario.posture_a])[0]
    out = np.empty(loop.N_STATES)
    loop.make_fill(np.cos, np.sin)(z0, loop.loop_parameters(scenario), out)
    # A at (0.2, 3) heading pi/2, B at (0, 2) heading 0: in A's frame the
    # error is x = (-1, 0.2, -pi/2); u = -K1 x = (1, -0.2) with K1 = eye(2, 3),
    # so u_a = 2 - 1 = 1 and r_a = 0.5 + 0.2 = 0.7.
    assert out[:6] == pytest.approx([0.0, 1.0, 0.7, 2.0, 0.0, 0.5], abs=1e-15)
    # P = diag(100/20, 10/4, 10/100); (B^T B)^-1 B^T P e = (5 * -1, 0.1 * -pi/2)
    # with e = x (x_m = 0); K1' = that times x^T; r = 0 leaves K2, x_m still.
    x = np.array([-1.0, 0.2, -np.pi / 2])
    expected = np.outer([-5.0, -0.05 * np.pi], x).ravel()
    assert out[6:12] == pytest.approx(expected, rel=1e-12)
    assert not out[12:].any()
    assert loop.posture_error(z0) == pytest.approx(x)


def test_peers_agree_with_the_package_in_smoke_mode():
    pytest.importorskip("jax")
    pytest.importorskip("diffrax")
    peers = _benchmark("peers")
    rows, info = peers.measure((2,), horizon=2.0, repeat=1, cold=False)
    solvers = {row["solver"] for row in rows}
    assert {"jax/diffrax Dopri5, vmap", "scipy solve_ivp RK45, stacked",
            "scipy solve_ivp DOP853, stacked"} <= solvers
    assert info["rtol"] == 1e-9
    for row in rows:
        assert row["finite"], row["solver"]
        # independent integrators at rtol 1e-9 over 2 s: a few 1e-9 apart
        assert row["max_posture_diff"] < 1e-6, row["solver"]
        assert row["max_state_diff"] < 1e-6, row["solver"]
    table = peers.markdown(rows, peers.describe(info, peers.machine()))
    assert table.count("\n| ") == len(rows) + 1


def test_the_benchmark_says_met_or_missed_by_the_factor():
    run = _benchmark("run")
    # 1,000 runs/s against a target of at least 3,000: a third of it
    assert run.verdict("paper_batch_runs_per_second", 1000.0, 3000) == \
        "**missed by 3.0x**"
    assert run.verdict("monte_carlo_speedup_over_loop", 240.0, 200) == \
        "met (1.20x)"
    # at most 1.2x the hand-written rhs: 1.0x is within it by 1.2
    assert run.verdict("fused_direct_over_handwritten", 1.0, 1.2) == \
        "met (1.20x)"
    assert run.verdict("fused_direct_over_handwritten", 2.4, 1.2) == \
        "**missed by 2.0x**"
    assert run.verdict("paper_batch_runs_per_cpu_second", 5.0, None) == "-"
