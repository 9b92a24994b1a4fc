"""The sample-time study against the sampled linear loop's spectrum."""

import control as ct
import matplotlib
import numpy as np
import pytest

from mrac_control import twr

matplotlib.use("Agg")


def linear_limit(name, lo=1e-3, hi=2.0):
    """Largest Ts with max |eig(Ad - Bd K)| < 1 (bisection)."""
    sc = twr.paper_scenario()
    K = twr.controller_blocks(name, sc).blocks[0].params["K"]
    plant = twr.linearized_plant(*sc.operating_point())

    def radius(Ts):
        d = ct.sample_system(plant, Ts)
        return max(abs(np.linalg.eigvals(d.A - d.B @ K)))

    assert radius(lo) < 1 < radius(hi)
    for _ in range(40):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if radius(mid) < 1 else (lo, mid)
    return lo


@pytest.mark.parametrize("name, grid, horizon", [
    ("place", [0.03, 0.035, 0.04, 0.045], 12.0),
    ("lqr", [0.5, 0.8, 1.0], 20.0),
])
def test_limit_agrees_with_the_sampled_linearisation(name, grid, horizon):
    study = twr.studies.sample_time_study(controllers=[name], sample_times=grid,
                                       horizon=horizon)
    limit = linear_limit(name)
    expected = max(Ts for Ts in grid if Ts < limit)
    assert study.limits[name] == expected
    beyond = study.table[study.table["sample_time"] > limit]
    assert not beyond["converged"].any()
    assert str(expected) in study.markdown()


def test_study_table_and_figure():
    study = twr.studies.sample_time_study(controllers=["kanayama"],
                                       sample_times=[0.01, 0.5], horizon=3.0)
    rows = study.table.set_index("sample_time")
    assert rows.loc[0.01, "converged"] and not rows.loc[0.5, "converged"]
    assert rows.loc[0.5, "final_window_error"] > 0.05 or rows.loc[0.5, "diverged"]
    assert np.isnan(rows.loc[0.5, "iae_position"]) == rows.loc[0.5, "diverged"]
    assert study.limits == {"kanayama": 0.01}
    assert "final 20 %" in study.criterion
    fig = twr.studies.plot_sample_time_study(study)
    assert fig.axes[0].get_xscale() == "log"
    with pytest.raises(ValueError, match=r"^metric:"):
        twr.studies.plot_sample_time_study(study, metric="nope")


@pytest.mark.parametrize("kwargs, pattern", [
    ({"sample_times": []}, r"^sample_times:"),
    ({"sample_times": [0.01, -0.1]}, r"^sample_times:"),
    ({"window": 1.5}, r"^window:"),
])
def test_bad_arguments(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        twr.studies.sample_time_study(controllers=["lqr"], horizon=1.0, **kwargs)
