"""Sweeps, Monte Carlo runs, executors and ``mrac-twr sweep``."""

import json
import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.metrics.tracking import METRIC_NAMES
from mrac_control.twr.metrics import tracking_metrics
from mrac_control.cli import main


def test_sweep_rows_are_the_interconnected_loops_metrics():
    base = twr.paper_scenario()
    frame = twr.sweeps.sweep({"heading_offset": [-0.5, 0.5],
                        "controller": ["mrac", "kanayama"]}, horizon=3.0)
    assert list(frame.columns) == ["run", "heading_offset", "controller",
                                   *METRIC_NAMES, "settled", "diverged",
                                   "divergence"]
    assert frame["heading_offset"].tolist() == [-0.5, -0.5, 0.5, 0.5]
    assert frame["controller"].tolist() == ["mrac", "kanayama"] * 2
    for row in frame.itertuples():
        psi = base.posture_a[2] + row.heading_offset
        sc = base.replace(posture_a=(base.posture_a[0], base.posture_a[1], psi))
        want = tracking_metrics(twr.simulate(sc, horizon=3.0, controller=row.controller,
                                             rtol=1e-10, atol=1e-12))
        for name in METRIC_NAMES:
            value = getattr(row, name)
            if want[name] is None:
                assert math.isnan(value) and not row.settled
            else:
                assert value == pytest.approx(want[name], rel=1e-6, abs=1e-7)
    assert frame.attrs["runs_per_second"] > 0 and frame.attrs["horizon"] == 3.0


def test_scenario_variant_parameters():
    base = twr.paper_scenario()
    sc = twr.sweeps.scenario_variant(base, dx_a=0.5, y_a=1.0, heading_offset=-0.25,
                               Q_scale=2.0, gamma=3.0)
    assert sc.posture_a == pytest.approx((0.7, 1.0, np.pi / 2 - 0.25))
    np.testing.assert_allclose(sc.Q, 2.0 * base.Q)
    assert sc.gamma_x == sc.gamma_r == 3.0
    assert base.posture_a == (0.2, 3.0, np.pi / 2)          # base unchanged
    with pytest.raises(ValueError, match="^Q_scale: must be > 0"):
        twr.sweeps.scenario_variant(base, Q_scale=-1.0)
    with pytest.raises(TypeError, match="^speed: not a sweep parameter"):
        twr.sweeps.scenario_variant(base, speed=1.0)


def test_monte_carlo_draws_from_the_ranges():
    frame = twr.sweeps.monte_carlo(5, seed=7, horizon=1.0,
                             ranges={"dx_a": (-0.2, 0.2), "psi_a": (0, 1)})
    again = twr.sweeps.monte_carlo(5, seed=7, horizon=1.0,
                             ranges={"dx_a": (-0.2, 0.2), "psi_a": (0, 1)})
    pd.testing.assert_frame_equal(frame, again)
    draws = np.random.default_rng(7)
    np.testing.assert_array_equal(frame["dx_a"], draws.uniform(-0.2, 0.2, 5))
    np.testing.assert_array_equal(frame["psi_a"], draws.uniform(0, 1, 5))


def test_unsettled_runs_have_nan_settling_time():
    """NaN (a float column), also when no run settles."""
    frame = twr.sweeps.monte_carlo(3, seed=0, horizon=0.1)
    assert frame["controller"].tolist() == ["mrac"] * 3   # named in each row
    assert not frame["settled"].any()
    assert frame["settling_time"].dtype == np.float64
    assert frame["settling_time"].isna().all()


def _small_monte_carlo(**kwargs):
    return twr.sweeps.monte_carlo(6, seed=3, horizon=2.0, chunk_size=2, progress=False,
                            **kwargs)


def test_same_rows_serially_on_a_process_pool_and_on_dask():
    serial = _small_monte_carlo()
    with ProcessPoolExecutor(2) as pool:
        pooled = _small_monte_carlo(executor=pool)
    pd.testing.assert_frame_equal(pooled, serial, check_exact=True)
    distributed = pytest.importorskip("distributed")
    # processes=False: one in-process worker thread, so that the test
    # does not start a second interpreter per worker.
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1,
                                  processes=False, dashboard_address=None) \
            as cluster, distributed.Client(cluster) as client:
        on_dask = _small_monte_carlo(executor=client.get_executor())
    pd.testing.assert_frame_equal(on_dask, serial, check_exact=True)


def test_progress_bar(capsys):
    twr.sweeps.monte_carlo(4, seed=1, horizon=0.5, chunk_size=2, progress=True)
    assert "4/4" in capsys.readouterr().err
    twr.sweeps.monte_carlo(4, seed=1, horizon=0.5, chunk_size=2, progress=False)
    assert capsys.readouterr().err == ""


BAD = [
    (twr.sweeps.sweep, ({},), {}, ValueError, r"^grid: needs at least one"),
    (twr.sweeps.sweep, ({"speed": [1.0]},), {}, ValueError,
     r"^grid: unknown parameter 'speed'"),
    (twr.sweeps.sweep, ({"dx_a": 1.0},), {}, TypeError,
     r"^grid\['dx_a'\]: expected a sequence"),
    (twr.sweeps.sweep, ({"dx_a": []},), {}, ValueError, r"^grid\['dx_a'\]: has no"),
    (twr.sweeps.sweep, ("dx_a",), {}, TypeError, r"^grid: expected a dict"),
    (twr.sweeps.sweep, ([{"Q_scale": -2.0}],), {}, ValueError,
     r"^grid\[0\]\.Q_scale: must be > 0"),
    # the scenario checks its fields when created: the row is named
    (twr.sweeps.sweep, ([{"dx_a": 0.0}, {"posture_a": (0, 0)}],), {}, ValueError,
     r"^grid\[1\]\.posture_a: expected 3 entries"),
    (twr.sweeps.sweep, ([{"posture_a": (0.0, 1.0), "psi_a": 0.1}],), {}, ValueError,
     r"^grid\[0\]\.posture_a: expected 3 entries"),
    (twr.sweeps.sweep, ([{"Q": np.eye(3) * 1j, "Q_scale": 2.0}],), {}, ValueError,
     r"^grid\[0\]\.Q: must be real"),
    (twr.sweeps.sweep, ({"controller": ["mrac", "pid"]},), {}, ValueError,
     r"^controller: unknown name .pid."),
    (twr.sweeps.sweep, ({"dx_a": [0.0]},), {"base": "paper"}, TypeError,
     r"^base: expected a Scenario"),
    (twr.sweeps.sweep, ({"dx_a": [0.0]},), {"executor": object()}, TypeError,
     r"^executor: expected a concurrent.futures.Executor"),
    (twr.sweeps.sweep, ({"dx_a": [0.0]},), {"chunk_size": 0}, ValueError,
     r"^chunk_size: must be > 0"),
    (twr.sweeps.sweep, ({"dx_a": [0.0]},), {"band": 0.0}, ValueError,
     r"^band: must be > 0"),
    (twr.sweeps.sweep, ({"dx_a": [0.0]},), {"progress": "yes"}, TypeError,
     r"^progress: expected None or a bool"),
    (twr.sweeps.sweep, ({"dx_a": [0.0]},), {"engine": "gpu"}, ValueError,
     r"^engine: sweep runs one of 'auto', 'compiled_dopri', 'compiled', "
     r"'generated'; got 'gpu'"),
    (twr.sweeps.monte_carlo, (0,), {}, ValueError, r"^n: must be > 0"),
    (twr.sweeps.monte_carlo, (2.5,), {}, TypeError, r"^n: expected an integer"),
    (twr.sweeps.monte_carlo, (2,), {"ranges": {"dx_a": (1.0, 0.0)}}, ValueError,
     r"^ranges\['dx_a'\]: expected finite low <= high"),
    (twr.sweeps.monte_carlo, (2,), {"ranges": {"dx_a": 1.0}}, TypeError,
     r"^ranges\['dx_a'\]: expected \(low, high\)"),
    (twr.sweeps.monte_carlo, (2,), {"ranges": {"controller": (0, 1)}}, ValueError,
     r"^ranges: unknown numeric parameter 'controller'"),
    (twr.sweeps.monte_carlo, (2,), {"ranges": {}}, TypeError,
     r"^ranges: expected a non-empty dict"),
    (twr.sweeps.monte_carlo, (2,), {"seed": -1}, ValueError, r"^seed: expected"),
    (twr.sweeps.monte_carlo, (2,), {"seed": "abc"}, TypeError, r"^seed: expected"),
]


@pytest.mark.parametrize("func, args, kwargs, error, message", BAD,
                         ids=[f"{i}-{b[4][1:14]}" for i, b in enumerate(BAD)])
def test_bad_input_names_the_argument(func, args, kwargs, error, message):
    with pytest.raises(error, match=message):
        func(*args, horizon=0.5, **kwargs)


def test_cli_sweep(capsys):
    assert main(["sweep", "--n", "4", "--seed", "2", "--horizon", "1", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["n"] == 4 and summary["seed"] == 2 and summary["horizon"] == 1.0
    assert summary["runs_per_second"] > 0
    final = summary["final_position"]
    assert final["q00"] <= final["q50"] <= final["q100"]
    want = twr.sweeps.monte_carlo(4, seed=2, horizon=1.0)["final_position"]
    assert final["q50"] == pytest.approx(float(np.median(want)), rel=1e-12)
    assert main(["sweep", "--n", "3", "--seed", "2", "--horizon", "1"]) == 0
    out = capsys.readouterr().out
    assert "settling time" in out and "runs/s" in out and "of 3" in out


@pytest.mark.parametrize("argv", [["sweep"], ["sweep", "--n", "0"],
                                  ["sweep", "--n", "2", "--seed", "-1"]])
def test_cli_sweep_bad_arguments(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    assert "error" in capsys.readouterr().err


def test_sweep_guards_reach_every_run():
    # the paper's 30 s take 175 steps: 2 s take more than 5, so every run
    # spends a budget of 5 and is a flagged row; the default budget passes
    grid = {"heading_offset": [-0.5, 0.5]}
    tight = twr.sweeps.sweep(grid, horizon=2.0, guards=mc.Guards(max_steps=5))
    assert tight["diverged"].all()
    assert tight["divergence"].str.contains("5 solver steps").all()
    assert not twr.sweeps.sweep(grid, horizon=2.0)["diverged"].any()
