"""The uncertainty study: metrics by hand, both runners, figure, CLI."""

import json
from concurrent.futures import ProcessPoolExecutor

import matplotlib
import numpy as np
import pandas as pd
import pytest

from mrac_control import twr
from mrac_control.twr.studies.uncertainty import (plot_uncertainty_study,
                                               uncertainty_grid,
                                               uncertainty_metrics,
                                               uncertainty_table)
from mrac_control.cli import main

matplotlib.use("Agg")

SMALL = {case: uncertainty_grid()[case]
         for case in ("nominal", "slip_u=0.5", "step slip 0.5 @ 10")}


def test_metrics_by_hand():
    t = np.linspace(0.0, 10.0, 101)
    x_e = np.where(t < 4.0, 1.0, 0.3)
    y_e = np.where(t < 4.0, 0.0, 0.4)      # |e| = 0.5 from t = 4 on
    w = np.array([1.0, -7.0, 2.0])
    m = uncertainty_metrics(t, x_e, y_e, w, -w, t_change=4.0)
    assert m["steady_error"] == pytest.approx(0.5)
    assert m["iae_after"] == pytest.approx(0.5 * 6.0)
    assert m["peak_wheel_speed"] == 7.0
    x_e[61:] = np.nan                      # a run stopped at t = 6 s
    m = uncertainty_metrics(t, x_e, y_e, w, w, t_change=4.0)
    assert m["iae_after"] == pytest.approx(0.5 * 2.0)


def test_study_separates_static_from_integral_action():
    # Slip 0.5 on the linear channel: a static law keeps an error (robot A
    # must be commanded 4 m/s for 2 m/s, which needs u_1 = -2 m/s of
    # feedback, so an error); integral action removes it.
    frame = twr.studies.uncertainty_study(["lqr", "lqi"], SMALL, horizon=30.0)
    steady = frame.set_index(["controller", "case"])["steady_error"]
    assert steady["lqr", "slip_u=0.5"] > 0.1
    assert steady["lqi", "slip_u=0.5"] < 1e-4
    assert steady["lqi", "step slip 0.5 @ 10"] < 0.01
    assert not frame["diverged"].any()
    # Peak wheel speed: at least the 2 m/s / 0.5 slip = 4 m/s at
    # R = 0.1 m the wheels need on the circle.
    peak = frame.set_index(["controller", "case"])["peak_wheel_speed"]
    assert peak["lqi", "slip_u=0.5"] >= 40.0 * 0.99


def test_batch_runner_agrees_with_simulate():
    want = twr.studies.uncertainty_study(["lqi"], SMALL, horizon=20.0)
    got = twr.studies.uncertainty_study(["lqi"], SMALL, horizon=20.0,
                                        engine="auto")
    for key in ("steady_error", "iae_after", "peak_wheel_speed"):
        np.testing.assert_allclose(got[key], want[key], rtol=1e-3,
                                   atol=1e-6)


def test_a_process_executor_gives_the_serial_rows():
    # each controller's runs are one task; the rows come back in order
    grid = {case: SMALL[case] for case in ("nominal", "slip_u=0.5")}
    serial = twr.studies.uncertainty_study(["lqr", "kanayama"], grid,
                                           horizon=3.0)
    with ProcessPoolExecutor(2) as pool:
        pooled = twr.studies.uncertainty_study(["lqr", "kanayama"], grid,
                                               horizon=3.0, executor=pool)
    pd.testing.assert_frame_equal(pooled, serial)
    assert list(pooled["controller"]) == ["lqr", "lqr", "kanayama",
                                          "kanayama"]


def test_an_executor_without_submit_is_refused():
    with pytest.raises(TypeError, match="^executor"):
        twr.studies.uncertainty_study(["lqr"], SMALL, horizon=1.0,
                                      executor=map)


def test_table_and_figure():
    frame = twr.studies.uncertainty_study(["lqr"], {
        "nominal": uncertainty_grid()["nominal"],
        "slip_u=0.5": uncertainty_grid()["slip_u=0.5"]}, horizon=10.0)
    text = uncertainty_table(frame)
    assert text.splitlines()[0] == "| case | lqr |"
    fig = plot_uncertainty_study(frame)
    lines = fig.axes[0].get_lines()
    assert [line.get_label() for line in lines] == ["lqr"]
    np.testing.assert_allclose(lines[0].get_xdata(), [0.5, 1.0])


@pytest.mark.parametrize("kwargs, name", [
    ({"controllers": ["nope"]}, "controllers"), ({"grid": {}}, "grid"),
    ({"horizon": -1.0}, "horizon")])
def test_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        twr.studies.uncertainty_study(**kwargs)
    with pytest.raises(ValueError, match="^channel"):
        plot_uncertainty_study(None, "slip_x")


def test_cli_json_and_unknown_case(tmp_path, capsys):
    code = main(["compare", "--uncertainty", "nominal", "slip_r=0.5",
                 "--controller", "lqi", "--horizon", "20", "--json",
                 "--out", str(tmp_path)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert [row["case"] for row in data["rows"]] == ["nominal", "slip_r=0.5"]
    assert data["rows"][1]["steady_error"] < 0.01   # lqr: 0.45 m
    assert (tmp_path / "uncertainty_slip_r.png").exists()
    assert main(["compare", "--uncertainty", "ice"]) == 2
    assert "--uncertainty" in capsys.readouterr().err


def test_dynamic_grid_cases():
    from mrac_control.twr.studies.uncertainty import dynamic_grid
    from mrac_control import twr
    grid = dynamic_grid(inner="mrac", factors=(3.0,), step_time=8.0,
                        payload=2.0)
    assert list(grid) == ["mrac nominal", "mrac mass=3x", "mrac inertia=3x",
                          "mrac payload 2x @ 8"]
    nominal = twr.DynamicOptions()
    for case, (robot, t_change) in grid.items():
        assert robot.inner == "mrac" and robot.nominal == nominal
        assert t_change == (8.0 if "payload" in case else 0.0)
    assert grid["mrac mass=3x"][0].options.mass == 30.0
    assert grid["mrac mass=3x"][0].options.inertia == 0.5
    assert grid["mrac inertia=3x"][0].options.inertia == 1.5
    assert grid["mrac payload 2x @ 8"][0].options.payload == ((8.0, 20.0,
                                                                1.0),)
    with pytest.raises(ValueError, match="^inner"):
        dynamic_grid(inner="pid")


def test_metrics_with_torques_by_hand():
    t = np.linspace(0.0, 2.0, 3)
    m = uncertainty_metrics(t, t * 0, t * 0, t, t, 0.0,
                            tau_R=[1.0, -4.0, np.nan], tau_L=[0.5, 2.0, 3.0])
    assert m["peak_torque"] == 4.0
    m = uncertainty_metrics(t, t * 0, t * 0, t, t, 0.0,
                            tau_R=[1.0, -4.0, np.nan], tau_L=[0.5, -6.0, 3.0])
    assert m["peak_torque"] == 6.0          # the left wheel's
    assert np.isnan(uncertainty_metrics(t, t, t, t, t)["peak_torque"])


def test_dynamic_study_on_both_runners_and_the_cli(tmp_path, capsys):
    from mrac_control.twr.studies.uncertainty import dynamic_grid
    grid = {case: dynamic_grid()[case]
            for case in ("pi mass=3x", "mrac payload 3x @ 10")}
    want = twr.studies.uncertainty_study(["lqr"], grid, horizon=20.0)
    got = twr.studies.uncertainty_study(["lqr"], grid, horizon=20.0,
                                        engine="auto")
    for key in ("steady_error", "iae_after", "peak_wheel_speed",
                "peak_torque"):
        np.testing.assert_allclose(got[key], want[key], rtol=1e-3,
                                   atol=1e-6)
    assert np.all(got["peak_torque"] > 0)
    code = main(["compare", "--robot", "dynamic", "--uncertainty",
                 "pi nominal", "pi mass=3x", "--controller", "lqr", "--horizon",
                 "20", "--json", "--out", str(tmp_path)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert [row["case"] for row in data["rows"]] == ["pi nominal",
                                                      "pi mass=3x"]
    assert all(row["peak_torque"] > 0 for row in data["rows"])
    assert (tmp_path / "uncertainty_pi_mass.png").exists()
    fig = plot_uncertainty_study(got.assign(case=["pi mass=3x", "pi nominal"]),
                                 "pi mass")
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_xdata(),
                               [1.0, 3.0])
    assert main(["compare", "--robot", "dynamic", "--uncertainty",
                 "slip_u=0.5"]) == 2
    assert "--robot dynamic" in capsys.readouterr().err


def test_figure_leaves_out_diverged_runs():
    import pandas as pd
    frame = pd.DataFrame([
        {"case": "nominal", "controller": "a", "steady_error": 1e-9,
         "diverged": False},
        {"case": "slip_u=0.5", "controller": "a", "steady_error": 0.2,
         "diverged": False},
        {"case": "slip_u=0.3", "controller": "a", "steady_error": 5.0,
         "diverged": True}])
    line = plot_uncertainty_study(frame).axes[0].get_lines()[0]
    np.testing.assert_allclose(line.get_xdata(), [0.5, 1.0])
    np.testing.assert_allclose(line.get_ydata(), [0.2, 1e-6])
    assert line.get_label() == "a (1 diverged)"
