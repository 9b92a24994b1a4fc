"""Memory budgets: a batch, a sweep and a noise grid are estimated first.

Each is refused with a `MemoryBudgetError` (a `ValueError` whose message
starts with the argument that makes it big) when the estimate is above
``memory_limit``, before anything big is allocated; below it, it runs.
The estimates are checked against hand counts of the paper loop:

- states (21): robot A's and robot B's postures (3 + 3), the reference
  model's x_m (3), K1 (2 x 3) and K2 (2 x 3);
- outputs (13): x_a, y_a, psi_a, x_b, y_b, psi_b, x_e, y_e, psi_e,
  u_a, r_a, u[0], u[1];
- inputs (5): u_b, r_b, r[0], r[1], r[2].
"""

import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import mrac_control
from mrac_control import MemoryBudgetError, _memory, twr
from mrac_control.twr.batch._runs import group_runs
from mrac_control.twr.simulate import time_points
from mrac_control import _memory as mem

STATES, OUTPUTS, INPUTS = 21, 13, 5


def paper_parameters(horizon):
    """Length of the paper loop's parameter vector, as the batch packs it."""
    scenario = twr.paper_scenario()
    group = group_runs([scenario], ["mrac"], time_points(scenario, horizon))[0]
    return group.theta.shape[1]


def hand_batch_bytes(runs, points, params):
    """8 bytes x runs x ((states + outputs + 2 inputs) points + 2 params)."""
    return 8 * runs * ((STATES + OUTPUTS + 2 * INPUTS) * points + 2 * params)


def test_batch_formula_against_a_hand_count():
    # 2 runs, 3 states, 4 outputs, 5 inputs, 6 parameters, 7 points:
    # 8 * 2 * ((3 + 4 + 2*5) * 7 + 2*6) = 16 * (119 + 12) = 2096
    assert _memory.batch_bytes(2, 3, 4, 5, 6, 7) == 2096


def test_noise_grid_formula_against_a_hand_count():
    # 1 s at 0.1 s: floor(10) + 4 = 14 samples; 3 channels * 14 * 8 = 336
    assert _memory.noise_points(1.0, 0.1) == 14
    assert _memory.noise_grid_bytes(14, 3) == 336


def test_sweep_formula_against_a_hand_count():
    # 1000 runs of 4096 B of rows, 2 workers of 250 runs of 100 B
    assert _memory.sweep_bytes(1000, 250, 100.0, 2) == (
        1000 * 4096 + 2 * 250 * 100)
    assert _memory.sweep_bytes(10, 250, 100.0) == 10 * 4096 + 10 * 100


def test_error_is_a_value_error_and_a_memory_error():
    assert issubclass(MemoryBudgetError, ValueError)
    assert issubclass(MemoryBudgetError, MemoryError)


def test_default_limit_is_a_quarter_of_physical_memory():
    total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    assert _memory.default_memory_limit() == total / 4


def test_default_limit_falls_back_without_sysconf(monkeypatch):
    def unavailable(name):
        raise ValueError(name)
    monkeypatch.setattr(_memory.os, "sysconf", unavailable)
    assert _memory.physical_memory() is None
    assert _memory.default_memory_limit() == 2 * 2 ** 30  # 8 GiB / 4


@pytest.mark.parametrize("bad, error", [(0, ValueError), (-1.0, ValueError),
                                        ("1GB", TypeError)])
def test_a_bad_limit_is_refused_by_name(bad, error):
    with pytest.raises(error, match="^memory_limit"):
        twr.batch.simulate_batch([twr.paper_scenario()], horizon=0.1, memory_limit=bad)


def test_a_batch_over_its_limit_is_refused_naming_scenarios():
    runs, T = 3, 1.0
    points = 101                       # 0, 0.01, ..., 1 s
    need = hand_batch_bytes(runs, points, paper_parameters(T))
    with pytest.raises(MemoryBudgetError, match="^scenarios: 3 runs") as info:
        twr.batch.simulate_batch([twr.paper_scenario()] * runs, horizon=T,
                            memory_limit=need - 1)
    assert info.value.estimate == need
    assert info.value.limit == need - 1
    assert "memory limit" in str(info.value)


def test_a_batch_under_its_limit_runs():
    runs, T = 2, 0.1
    need = hand_batch_bytes(runs, 11, paper_parameters(T))
    batch = twr.batch.simulate_batch([twr.paper_scenario()] * runs, horizon=T,
                                memory_limit=need)
    assert batch.states.shape == (runs, STATES, 11)
    assert batch.outputs.shape == (runs, OUTPUTS, 11)


def test_a_monte_carlo_over_its_limit_is_refused_before_drawing():
    n, T = 10, 0.02                    # 3 time points
    run = hand_batch_bytes(1, 3, paper_parameters(T))
    need = n * _memory.SWEEP_ROW_BYTES + n * run   # one chunk of 10 runs
    with pytest.raises(MemoryBudgetError, match="^n: 10 runs") as info:
        twr.sweeps.monte_carlo(n, seed=0, horizon=T, memory_limit=need - 1)
    assert info.value.estimate == need


def test_a_monte_carlo_under_its_limit_runs():
    n, T = 4, 0.02
    need = n * (_memory.SWEEP_ROW_BYTES
                + hand_batch_bytes(1, 3, paper_parameters(T)))
    frame = twr.sweeps.monte_carlo(n, seed=0, horizon=T, memory_limit=need)
    assert len(frame) == n


def test_a_grid_over_its_limit_is_refused_before_its_rows_are_built():
    # 10^4 x 10^4 = 10^8 runs: refused without building 10^8 rows
    grid = {"dx_a": np.zeros(10_000), "dy_a": np.zeros(10_000)}
    with pytest.raises(MemoryBudgetError, match="^grid: 100,000,000 runs"):
        twr.sweeps.sweep(grid, horizon=0.02, memory_limit=1e9)


def test_a_noise_signal_over_its_limit_is_refused_naming_spacing():
    noise = twr.NoiseSignal([0.01, 0.01, 0.005], spacing=0.1, memory_limit=335)
    with pytest.raises(MemoryBudgetError, match="^spacing: ") as info:
        noise.table(1.0)
    assert info.value.estimate == 336


def test_a_noise_signal_under_its_limit_gives_the_same_samples():
    noise = twr.NoiseSignal([0.01, 0.01, 0.005], spacing=0.1, seed=3,
                            memory_limit=336)
    table = noise.table(1.0)
    assert table.shape == (3, 14)
    np.testing.assert_array_equal(table, noise.samples(np.arange(14)))
    # a longer grid than the limit allows is refused, the short one kept
    with pytest.raises(MemoryBudgetError, match="^spacing: "):
        noise.table(2.0)
    np.testing.assert_array_equal(noise.table(1.0), table)


def test_a_long_noise_table_grows_in_chunks_with_the_same_samples():
    noise = twr.NoiseSignal(0.1, spacing=1e-3, seed=5)
    short = noise.table(0.5).copy()
    long = noise.table(5.0)            # 5004 samples: 5 chunks of 1024
    np.testing.assert_array_equal(long[:, :short.shape[1]], short)
    picks = np.array([0, 1023, 1024, 3000, 5003])
    np.testing.assert_array_equal(long[:, picks], noise.samples(picks))


TOO_FINE = twr.RobotOptions(noise_std=0.01, noise_spacing=1e-12)


def test_a_scenario_with_a_too_fine_noise_grid_is_refused_naming_noise_spacing():
    # 2 s / 1e-12 s = 2e12 samples x 3 channels x 8 B = 48 TB
    scenario = twr.paper_scenario().replace(robot=TOO_FINE)
    with pytest.raises(MemoryBudgetError, match="^noise_spacing: 1e-12 s"):
        twr.simulate(scenario, horizon=2.0)


def test_a_batch_with_a_too_fine_noise_grid_is_refused_naming_noise_spacing():
    scenario = twr.paper_scenario().replace(robot=TOO_FINE)
    with pytest.raises(MemoryBudgetError,
                       match=r"^scenarios\[0\]\.noise_spacing: 1e-12 s"):
        twr.batch.simulate_batch([scenario], horizon=2.0)


def test_the_cli_refuses_a_runaway_sweep_before_simulating():
    root = pathlib.Path(mrac_control.__file__).resolve().parents[1]
    env = {**os.environ, "PYTHONPATH": str(root)}
    result = subprocess.run(
        [sys.executable, "-m", "mrac_control", "sweep", "--n", "100000000",
         "--seed", "0", "--horizon", "0.02"],
        capture_output=True, text=True, env=env, timeout=120)
    assert result.returncode == 2
    assert result.stdout == ""
    err = result.stderr.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("mrac-twr sweep: error: --n: 100,000,000 runs")
    assert "over the memory limit" in err[0]


# ----------------------------------------------------------------------
# Memory estimates against their formulas, limits at their boundary.

def test_estimates_by_their_formulas():
    # 8 N ((n_z + n_y + 2 n_u) n_t + 2 n_theta)
    assert mem.batch_bytes(3, 4, 5, 2, 7, 10) == 8 * 3 * ((4 + 5 + 4) * 10 + 14)
    assert mem.noise_points(1.0, 0.3) == 3 + 4
    assert mem.noise_points(1.0, 0.25) == 4 + 4
    assert mem.noise_grid_bytes(100, 3) == 2400
    # N b_row + w min(N, c) b_run
    assert mem.sweep_bytes(10, 4, 1000, workers=3) == 10 * 4096 + 3 * 4 * 1000
    assert mem.sweep_bytes(2, 4, 1000) == 2 * 4096 + 2 * 1000
    assert (mem.FLOAT_BYTES, mem.DEFAULT_FRACTION, mem.SWEEP_ROW_BYTES) == (
        8, 0.25, 4096)
    assert mem.FALLBACK_MEMORY == 8 * 2 ** 30


def test_format_and_limits():
    assert mem.format_bytes(999) == "999 B"
    assert mem.format_bytes(1000) == "1 kB"
    assert mem.format_bytes(2.4e9) == "2.4 GB"
    assert mem.format_bytes(1e12) == "1 TB"
    mem.check_memory(100.0, 100.0, "n", "runs", "fewer")     # equal is fine
    with pytest.raises(mem.MemoryBudgetError, match=r"^n: runs need about "
                       r"101 B, over the memory limit of 100 B"):
        mem.check_memory(101.0, 100.0, "n", "runs", "fewer")
    assert mem.as_memory_limit(5.0) == 5.0
    assert mem.as_memory_limit(None) == mem.default_memory_limit()
    with pytest.raises(ValueError, match="^memory_limit: must be > 0"):
        mem.as_memory_limit(0)


def test_default_limit_is_a_quarter_of_the_memory(monkeypatch):
    monkeypatch.setattr(mem, "physical_memory", lambda: 16e9)
    assert mem.default_memory_limit() == 4e9
    monkeypatch.setattr(mem, "physical_memory", lambda: None)
    assert mem.default_memory_limit() == 0.25 * 8 * 2 ** 30


def test_noise_grid_check_names_its_argument():
    assert mem.check_noise_grid(1.0, 0.25, 3, 1e9, "noise_spacing") == 8
    with pytest.raises(mem.MemoryBudgetError, match=r"^noise_spacing: 0.25 s over "
                       r"1 s \(8 samples x 3 channels x 2 copies\)"):
        mem.check_noise_grid(1.0, 0.25, 3, 100.0, "noise_spacing", copies=2)
