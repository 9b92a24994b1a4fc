"""The uncertainty study's default grid, case by case (its docstring)."""

import pytest

from mrac_control.twr.studies.uncertainty import (STUDY_WHEEL_LIMIT,
                                                  uncertainty_grid)


def test_the_grid_has_each_documented_case():
    grid = uncertainty_grid(slips=(0.5, 1.5), step_time=4.0)
    assert list(grid) == [
        "nominal", "slip_u=0.5", "slip_u=1.5", "slip_r=0.5", "slip_r=1.5",
        "radius R/L=1.05/0.95", "radius R/L=1.1/0.9", "step slip 0.5 @ 4",
        "step bias 0.1 @ 4"]
    for k in (0.5, 1.5):                    # slip on one channel only
        assert grid[f"slip_u={k:g}"][0].slip == pytest.approx((k, 1.0))
        assert grid[f"slip_r={k:g}"][0].slip == pytest.approx((1.0, k))
    assert grid["radius R/L=1.1/0.9"][0].radius_error == pytest.approx(
        (1.1, 0.9))
    # constant cases change at 0, the steps at step_time; every case
    # under the study's wheel limit
    assert [t for _, t in grid.values()] == [0.0] * 7 + [4.0, 4.0]
    assert {opts.max_wheel_speed for opts, _ in grid.values()} == {
        STUDY_WHEEL_LIMIT}
