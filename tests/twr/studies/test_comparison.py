"""Comparison of controllers: the table, its markdown and the overlays."""

import math

import matplotlib.figure
import numpy as np
import pandas as pd
import pytest

from mrac_control.twr.metrics.tracking import METRIC_NAMES
from mrac_control.twr.studies import (compare, comparison_table,
                                      markdown_table, plot_error_overlay,
                                      plot_path_overlay, run_comparison)
from mrac_control.twr.metrics import tracking_metrics
from mrac_control.twr.studies import comparison as comparison_module
from mrac_control.twr import lqr_law, paper_scenario, simulate

T = 2.0


@pytest.fixture(scope="module")
def responses():
    return run_comparison(("lqr", "kanayama"), ("paper", "line"), horizon=T)


def test_one_row_per_controller_and_scenario(responses):
    frame = comparison_table(responses)
    assert list(frame.columns) == ["scenario", "controller", *METRIC_NAMES]
    assert list(zip(frame.scenario, frame.controller)) == [
        ("paper", "lqr"), ("paper", "kanayama"),
        ("line", "lqr"), ("line", "kanayama")]
    # each row holds the metrics of that pair run on its own
    alone = tracking_metrics(simulate(paper_scenario(), T, controller="lqr"))
    row = frame.iloc[0]
    for key in METRIC_NAMES:
        if alone[key] is None:
            assert math.isnan(row[key])
        else:
            assert row[key] == pytest.approx(alone[key], rel=1e-9, abs=1e-12)


def test_compare_is_run_then_table():
    frame = compare(("kanayama",), ("line",), horizon=1.0, band=0.5)
    assert frame.shape == (1, 2 + len(METRIC_NAMES))
    # Kanayama starts 1.02 m off and is fast: inside 0.5 m well before 1 s
    assert 0.0 < frame.settling_time[0] < 1.0


def test_compare_settles_in_a_band_of_5_cm_by_default():
    # the LQR loop's error decays at about 1.06 /s near 5 cm (see
    # test_unsettled_is_nan), so a band 5 % wider is reached about
    # ln(1.05) / 1.06 = 0.05 s earlier, several output intervals
    def settling(**band):
        return compare(("lqr",), ("paper",), horizon=6.0,
                       **band).settling_time[0]

    default = settling()
    assert 2.8 < default < 6.0
    assert default == settling(band=0.05)
    assert settling(band=0.0525) < default < settling(band=0.0475)


def test_unsettled_is_nan(responses):
    # the slowest pole of the linearised LQR loop (default weights, paper
    # operating point) has real part about -1.06, so from 1.02 m the error
    # needs about ln(1.02 / 0.05) / 1.06 = 2.8 s to reach 5 cm: after 2 s
    # it has not settled, and the settling time must be missing
    frame = comparison_table(responses, band=0.05)
    paper_lqr = frame[(frame.scenario == "paper")
                      & (frame.controller == "lqr")]
    assert math.isnan(paper_lqr.settling_time.iloc[0])
    assert frame.settling_time.dtype == float


def test_user_block_and_scenario_object_labels():
    block = lqr_law(2.0, 0.5, Q=10.0, name="lqr_q10")
    scenario = paper_scenario().replace(name="mine")
    result = run_comparison((block, "kanayama"), (scenario,), horizon=0.5)
    assert list(result) == ["mine"]
    assert list(result["mine"]) == ["lqr_q10", "kanayama"]


def test_names_checked_before_simulating(monkeypatch):
    calls = []
    monkeypatch.setattr(comparison_module, "simulate",
                        lambda *a, **k: calls.append(a))
    with pytest.raises(ValueError, match=r"^controller: unknown name 'pid'"):
        run_comparison(("lqr", "pid"), ("paper",))
    with pytest.raises(ValueError, match=r"^scenario: unknown name 'oval'"):
        run_comparison(("lqr",), ("paper", "oval"))
    with pytest.raises(ValueError, match=r"^controllers: repeated names"):
        run_comparison(("lqr", "lqr"), ("paper",))
    with pytest.raises(ValueError, match=r"^scenarios: repeated names"):
        run_comparison(("lqr",), ("paper", paper_scenario()))
    with pytest.raises(ValueError, match=r"^controllers: expected at least"):
        run_comparison((), ("paper",))
    with pytest.raises(TypeError, match=r"^controllers: expected names"):
        run_comparison((3,), ("paper",))
    assert calls == []


def test_markdown_table_by_hand():
    frame = pd.DataFrame({"scenario": ["a", "b|c"],
                          "iae": [1.23456, 0.000123456],
                          "settle": [2.5, float("nan")]})
    text = markdown_table(frame, {"scenario": "scenario", "iae": "IAE",
                                  "settle": "settle [s]"})
    assert text == ("| scenario | IAE | settle [s] |\n"
                    "|:---|---:|---:|\n"
                    "| a | 1.23 | 2.5 |\n"
                    "| b\\|c | 0.000123 | - |")
    assert markdown_table(frame, ["iae"], precision=2, na_rep="never") == (
        "| iae |\n|---:|\n| 1.2 |\n| 0.00012 |")


def test_markdown_table_default_columns(responses):
    text = markdown_table(comparison_table(responses))
    lines = text.splitlines()
    assert len(lines) == 2 + 4
    assert lines[0].startswith("| scenario | controller | IAE pos [m s] |")
    assert all(line.count("|") == 13 for line in lines)


def test_markdown_table_bad_input():
    frame = pd.DataFrame({"a": [1.0]})
    with pytest.raises(ValueError, match=r"^columns: not in the frame"):
        markdown_table(frame, ["b"])
    with pytest.raises(ValueError, match=r"^precision:"):
        markdown_table(frame, precision=0)
    with pytest.raises(TypeError, match=r"^frame:"):
        markdown_table({"a": [1.0]})


def test_path_overlay(responses):
    fig = plot_path_overlay(responses["paper"])
    assert isinstance(fig, matplotlib.figure.Figure)
    ax = fig.axes[0]
    labels = [line.get_label() for line in ax.get_lines()
              if not line.get_label().startswith("_")]
    assert labels == ["reference (TWR B)", "lqr", "kanayama"]
    # the lqr line is robot A's path under LQR
    lqr_line = [l for l in ax.get_lines() if l.get_label() == "lqr"][0]
    np.testing.assert_array_equal(lqr_line.get_xdata(),
                                  responses["paper"]["lqr"].outputs[0])
    assert "paper" in ax.get_title()


def test_error_overlay(responses):
    fig = plot_error_overlay(responses["line"], band=0.1)
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    kan = [l for l in ax.get_lines() if l.get_label() == "kanayama"][0]
    resp = responses["line"]["kanayama"]
    x_e, y_e = resp.outputs[6], resp.outputs[7]
    np.testing.assert_allclose(kan.get_ydata(), np.hypot(x_e, y_e))
    assert any(l.get_label() == "band 0.1 m" for l in ax.get_lines())
    lin = plot_error_overlay(responses["line"], log=False, band=None)
    assert lin.axes[0].get_yscale() == "linear"


def test_overlay_bad_input():
    with pytest.raises(ValueError, match=r"^responses:"):
        plot_path_overlay({})
    with pytest.raises(ValueError, match=r"^responses:"):
        plot_error_overlay([1, 2])
