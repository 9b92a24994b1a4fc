"""Memory estimates against their formulas, limits at their boundary."""

import pytest

from mrac_control import _memory as mem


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
