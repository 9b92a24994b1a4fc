"""Summary, figures and the ``mrac-twr paper`` command."""

import json
import subprocess
import sys

import matplotlib.figure
import numpy as np
import pytest

from mrac_control import twr
from mrac_control.cli import main


def test_settling_time_by_hand():
    t = np.arange(6.0)
    assert twr.metrics.settling_time(t, [1, 0.5, 0.01, 0.2, 0.01, 0.0], band=0.05) == 4.0
    assert twr.metrics.settling_time(t, [0.0] * 6) == 0.0
    assert twr.metrics.settling_time(t, [0, 0, 0, 0, 0, 1.0]) is None
    # exp(-t) leaves the band 0.05 at t = ln 20.
    t = np.linspace(0, 10, 100001)
    assert twr.metrics.settling_time(t, np.exp(-t)) == pytest.approx(np.log(20), abs=1e-4)
    with pytest.raises(ValueError, match="band: must be > 0"):
        twr.metrics.settling_time(t, np.exp(-t), band=0)
    with pytest.raises(ValueError, match="error: expected 100001 entries"):
        twr.metrics.settling_time(t, [1.0, 2.0])


@pytest.fixture(scope="module")
def short_response():
    return twr.simulate(twr.paper_scenario(), horizon=6.0)


def test_summary_of_a_response(short_response):
    s = twr.metrics.tracking_summary(short_response)
    err = twr.metrics.position_error(short_response)
    assert s["final_position_error"] == pytest.approx(err[-1])
    assert s["horizon"] == pytest.approx(6.0)
    assert s["settling_time"] is None            # not yet settled at 6 s
    assert np.array(s["K1"]).shape == (2, 3) and np.array(s["K2"]).shape == (2, 3)
    json.dumps(s)


def test_figures_are_returned_not_shown(short_response):
    fig3 = twr.plots.plot_paths(short_response)
    assert isinstance(fig3, matplotlib.figure.Figure)
    ax = fig3.axes[0]
    assert ax.get_aspect() == 1.0
    lines = ax.get_lines()
    np.testing.assert_allclose(lines[0].get_xdata(), twr.metrics.signal(short_response, "x_b"))
    fig4 = twr.plots.plot_postures(short_response)
    assert len(fig4.axes) == 3
    figg = twr.plots.plot_gains(short_response)
    assert len(figg.axes[0].get_lines()) == 6 and len(figg.axes[1].get_lines()) == 6


def test_signal_names_a_missing_label(short_response):
    with pytest.raises(ValueError, match="no output or state named 'z'"):
        twr.metrics.signal(short_response, "z")


def test_cli_paper_writes_figures_and_json(tmp_path, capsys):
    assert main(["paper", "--horizon", "4", "--out", str(tmp_path), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["horizon"] == pytest.approx(4.0)
    for name in ("fig3_paths.png", "fig4_postures.png", "gains.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    assert set(summary) >= {"final_position_error", "final_heading_error",
                            "settling_time", "K1", "K2", "figures"}


def test_cli_paper_text_summary(tmp_path, capsys):
    assert main(["paper", "--horizon", "2", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "final position error" in out and "never stays under 5 cm" in out


@pytest.mark.parametrize("argv", [["paper", "--horizon", "-3"], ["paper", "--horizon", "abc"],
                                  ["paper", "--bogus"], ["fly"], []])
def test_cli_rejects_bad_arguments(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err and "error:" in err[-1]


def test_python_dash_m_runs_the_cli():
    out = subprocess.run([sys.executable, "-m", "mrac_control", "--help"],
                         capture_output=True, text=True, check=True).stdout
    assert "paper" in out
