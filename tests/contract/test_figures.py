"""The figures: sampled runs get their own files and titles, the K2 panel
says when K2 cannot adapt, the uncertainty plot's legend and lines."""

import matplotlib
import matplotlib.figure
import numpy as np
import pandas as pd
import pytest

from mrac_control import twr
from mrac_control.cli import main

matplotlib.use("Agg")

PLAIN = ("fig3_paths.png", "fig4_postures.png", "gains.png")


@pytest.fixture
def titles(monkeypatch):
    """File name -> title of the top axes, of every figure saved."""
    seen = {}
    save = matplotlib.figure.Figure.savefig

    def record(fig, fname, *args, **kwargs):
        seen[str(fname).rsplit("/", 1)[-1]] = fig.axes[0].get_title()
        return save(fig, fname, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", record)
    return seen


def test_a_sampled_paper_run_writes_its_own_files_and_titles(tmp_path, titles):
    assert main(["paper", "--horizon", "1", "--out", str(tmp_path)]) == 0
    assert main(["paper", "--horizon", "1", "--sample-time", "0.05",
                 "--out", str(tmp_path)]) == 0
    sampled = ("fig3_paths_Ts0.05.png", "fig4_postures_Ts0.05.png",
               "gains_Ts0.05.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(PLAIN + sampled)
    assert titles["fig3_paths.png"] == "Trajectories of TWR A and TWR B"
    assert titles["fig4_postures.png"] == "Posture of TWR A and TWR B"
    assert titles["gains.png"] == "Adaptive gains"
    for plain, name in zip(PLAIN, sampled):
        assert titles[name] == titles[plain] + " (sampled, Ts = 0.05 s)"


def test_a_delayed_run_does_not_overwrite_the_undelayed_one(tmp_path, titles):
    assert main(["paper", "--horizon", "1", "--sample-time", "0.05", "--delay", "2",
                 "--out", str(tmp_path)]) == 0
    assert (tmp_path / "gains_Ts0.05_delay2.png").exists()
    assert titles["gains_Ts0.05_delay2.png"] == (
        "Adaptive gains (sampled, Ts = 0.05 s, delay 2 samples)")


def _k2_texts(fig):
    return [text.get_text() for text in fig.axes[1].texts]


def test_the_k2_panel_says_k2_does_not_adapt_when_r_is_zero():
    # The paper's r = 0: K2' = -(B'B)^-1 B'P e r' = 0.
    response = twr.simulate(twr.paper_scenario(), horizon=1.0)
    fig = twr.plots.plot_gains(response)
    assert len(fig.axes) == 2
    assert _k2_texts(fig) == ["r = 0: K2 does not adapt"]
    for line in fig.axes[1].get_lines():
        assert np.ptp(line.get_ydata()) == 0.0


def test_no_note_when_k2_adapts():
    response = twr.simulate(twr.paper_scenario().replace(r=(0.1, 0.0, 0.0)),
                            horizon=1.0)
    fig = twr.plots.plot_gains(response)
    assert len(fig.axes) == 2 and _k2_texts(fig) == []
    assert max(np.ptp(line.get_ydata()) for line in fig.axes[1].get_lines()) > 0


def _frame():
    """Two controllers with the same errors: their lines coincide."""
    rows = [{"controller": name, "case": case, "steady_error": err,
             "diverged": False}
            for name in ("lqr", "place", "kanayama")
            for case, err in (("nominal", 1e-3), ("slip_u=0.5", 0.1),
                              ("slip_u=0.8", 0.02))]
    return pd.DataFrame(rows)


def test_uncertainty_plot_legend_outside_and_distinct_lines():
    fig = twr.studies.plot_uncertainty_study(_frame(), "slip_u")
    ax = fig.axes[0]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legend = ax.get_legend().get_window_extent(renderer)
    axes = ax.get_window_extent(renderer)
    assert legend.x0 >= axes.x1                  # right of the axes: no overlap
    lines = ax.get_lines()
    assert [line.get_label() for line in lines] == ["lqr", "place", "kanayama"]
    for line in lines:                           # the same points under each
        np.testing.assert_array_equal(line.get_xdata(), [0.5, 0.8, 1.0])
    styles = {(line.get_linestyle(), line.get_marker()) for line in lines}
    assert len({s for s, _ in styles}) == 3 and len({m for _, m in styles}) == 3
    assert all(line.get_markerfacecolor() == "none" for line in lines)
