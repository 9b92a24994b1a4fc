"""The controllers compared on the Bullet Husky: study and ``mrac-twr bullet``.

Short runs (4 s). The study's numbers are recomputed by hand from a
`simulate_bullet` response of the same run (Bullet is deterministic, so
the same arguments give the same run bit for bit): the late error as the
mean of hypot(x_e, y_e) over the last quarter, the time at the limits as
the count of samples whose commanded |u_a| or |r_a| exceeds 1.0 m/s or
2.0 rad/s.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

pybullet = pytest.importorskip("pybullet")

from mrac_control import twr  # noqa: E402
from mrac_control.twr.studies import husky_study as study  # noqa: E402
from mrac_control.cli import main  # noqa: E402
from mrac_control.twr.bullet import simulate_bullet  # noqa: E402

T = 4.0
OFFSET = (0.0, -1.0, 0.0)
CONTROLLERS = ("kanayama", "mrac")


@pytest.fixture(scope="module")
def table():
    return study.husky_study(CONTROLLERS, ["circle"], T, inner_loops=["none"],
                             progress=False)


@pytest.fixture(scope="module")
def kanayama_run():
    return simulate_bullet("kanayama", twr.circle(radius=4.0, speed=0.8), T,
                           sample_time=0.02, offset=OFFSET)


def test_study_columns_and_rows(table):
    assert list(table.columns) == list(study.STUDY_COLUMNS)
    assert list(table["controller"]) == list(CONTROLLERS)
    assert list(table["trajectory"]) == ["circle", "circle"]
    assert not table["flipped"].any() and not table["diverged"].any()


def test_late_error_and_iae_by_hand(table, kanayama_run):
    t = kanayama_run.time
    d = np.hypot(kanayama_run.outputs["x_e"], kanayama_run.outputs["y_e"])
    last_quarter = t >= 0.75 * T
    assert last_quarter.sum() == 51                  # samples 3.00 .. 4.00 s
    row = table.iloc[0]
    assert row["late_error"] == pytest.approx(d[last_quarter].mean(),
                                              rel=1e-12)
    iae = np.sum(0.5 * (d[1:] + d[:-1]) * np.diff(t))
    assert row["iae"] == pytest.approx(iae, rel=1e-12)


def test_at_limit_fraction_and_peaks_by_hand(table, kanayama_run):
    u, r = kanayama_run.outputs["u_demand"], kanayama_run.outputs["r_demand"]
    beyond = sum(1 for a, b in zip(u, r) if abs(a) > 1.0 or abs(b) > 2.0)
    row = table.iloc[0]
    assert row["at_limit"] == pytest.approx(beyond / len(u), rel=1e-12)
    assert row["peak_u"] == pytest.approx(max(abs(u)))
    assert row["peak_r"] == pytest.approx(max(abs(r)))
    # the demand went beyond the limits; the controller, built for them,
    # commanded within them
    assert row["peak_r"] > 2.0
    assert np.max(np.abs(kanayama_run.outputs["r_a"])) <= 2.0
    assert np.isnan(row["learned_efficiency"])


def test_study_rows_cover_every_inner_loop():
    rows = study.husky_study(["lqr"], ["circle"], 0.5, progress=False)
    assert list(rows["inner_loop"]) == ["none", "pi", "adaptive"]
    assert rows["learned_efficiency"].isna().tolist() == [True, True, False]


def test_figure_eight_within_the_husky_limits():
    """Its peak speed and turn rate, from the lemniscate's closed form.

    x = a sin wt, y = b sin 2wt with a = 4 m, b = 2 m, w = 2 pi / 40:
    speed sqrt(x'^2 + y'^2), peak w sqrt(a^2 + 4 b^2) at the crossing;
    turn rate (x' y'' - y' x'') / (x'^2 + y'^2).
    """
    path = study._trajectory("figure-eight")
    a, b, w = 4.0, 2.0, 2 * np.pi / 40.0
    t = np.linspace(0.0, 40.0, 40001)
    dx, dy = a * w * np.cos(w * t), 2 * b * w * np.cos(2 * w * t)
    ddx, ddy = -a * w**2 * np.sin(w * t), -4 * b * w**2 * np.sin(2 * w * t)
    speed = np.hypot(dx, dy)
    turn = (dx * ddy - dy * ddx) / speed**2
    assert np.max(speed) == pytest.approx(w * np.sqrt(a**2 + 4 * b**2))
    assert np.max(speed) < 1.0 and np.max(np.abs(turn)) < 2.0
    np.testing.assert_allclose(path.speed(t), speed, rtol=1e-9)
    np.testing.assert_allclose(path.yaw_rate(t), turn, rtol=1e-9,
                               atol=1e-12)
    assert twr.check_feasibility(path, max_speed=1.0, max_yaw_rate=2.0,
                                 horizon=40.0).feasible


def test_default_controllers_leave_out_mrac_saturation():
    assert "mrac_saturation" not in study.HUSKY_CONTROLLERS
    assert set(study.HUSKY_CONTROLLERS) == set(twr.CONTROLLERS) - {
        "mrac_saturation"}


@pytest.mark.parametrize("kwargs, match", [
    ({"trajectories": ["oval"]}, "^trajectories: unknown name 'oval'"),
    ({"trajectories": []}, "^trajectories: needs at least one"),
    ({"controllers": ["pid"]}, "^controllers: unknown name 'pid'"),
    ({"controllers": ["mrac_saturation"]}, "^controllers: 'mrac_saturation'"),
    ({"horizon": -1.0}, "^horizon:"),
    ({"horizon": 0.01}, "^horizon: shorter than one sample"),
    ({"offset": (0.0, 1.0)}, "^offset"),
])
def test_study_bad_input(kwargs, match):
    args = {"controllers": ["kanayama"], "trajectories": ["circle"],
            "horizon": 1.0, "progress": False, **kwargs}
    with pytest.raises(ValueError, match=match):
        study.husky_study(**args)


def test_responses_only_without_an_executor():
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(1) as pool, pytest.raises(
            ValueError, match="^return_responses"):
        study.husky_study(["kanayama"], ["circle"], 1.0, executor=pool,
                          progress=False, return_responses=True)


def test_cli_json_rows(capsys):
    code = main(["bullet", "--controller", "kanayama", "lqr",
                 "--trajectory", "circle", "--horizon", "1", "--json"])
    assert code == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert [row["controller"] for row in data["rows"]] == ["kanayama", "lqr"]
    assert set(data["rows"][0]) == set(study.STUDY_COLUMNS)
    assert data["figures"] == []
    assert "husky study" in captured.err                    # progress bar


def test_cli_table_and_figure(tmp_path, capsys):
    code = main(["bullet", "--controller", "kanayama", "--trajectory",
                 "figure-eight", "--horizon", "1", "--out", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    table = [line for line in out.splitlines() if line.startswith("|")]
    assert table[2].startswith("| kanayama | none | figure-eight |")
    png = tmp_path / "bullet_figure-eight.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_unknown_trajectory(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bullet", "--trajectory", "oval"])
    assert exc.value.code == 2
    assert "invalid choice: 'oval'" in capsys.readouterr().err


def test_cli_missing_pybullet_names_the_extra(monkeypatch, capsys):
    for name in ("mrac_control.twr.bullet", "mrac_control.twr.models.bullet_world"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.setitem(sys.modules, "pybullet", None)
    code = main(["bullet", "--controller", "kanayama", "--horizon", "1"])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("mrac-twr bullet: error:")
    assert 'pip install "mrac_control[bullet]"' in err


def test_help_does_not_import_pybullet():
    code = ("import sys, mrac_control.cli as c\n"
            "try:\n    c.main(['--help'])\nexcept SystemExit:\n    pass\n"
            "try:\n    c.main(['bullet', '--help'])\n"
            "except SystemExit:\n    pass\n"
            "assert 'pybullet' not in sys.modules")
    result = subprocess.run([sys.executable, "-c", code],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "bullet" in result.stdout and "--trajectory" in result.stdout


@pytest.mark.parametrize("name", ["husky_study", "husky_metrics"])
def test_docstrings_validate(name):
    validate = pytest.importorskip("numpydoc.validate").validate
    ignored = {"ES01", "EX01", "SA01"}
    result = validate(f"mrac_control.twr.studies.husky_study.{name}")
    assert [e for e in result["errors"] if e[0] not in ignored] == []


def test_docstring_example_runs():
    import doctest

    outcome = doctest.testmod(study, optionflags=doctest.ELLIPSIS)
    assert outcome.attempted >= 1 and outcome.failed == 0


def test_executor_rows_are_the_serial_rows():
    """Each run its own Bullet client: a pool gives the same numbers."""
    from concurrent.futures import ThreadPoolExecutor

    args = (["kanayama", "lqr"], ["figure-eight"], 1.0)
    serial = study.husky_study(*args, progress=False)
    with ThreadPoolExecutor(2) as pool:
        pooled = study.husky_study(*args, executor=pool, progress=False)
    assert pooled.equals(serial)


def test_metrics_on_a_constructed_response():
    """Known signals in, the numbers the docstring defines out."""
    import mrac_control as mc
    from types import SimpleNamespace

    t = np.linspace(0.0, 4.0, 5)                 # late quarter: t >= 3
    one = np.ones(5)
    signals = {
        "x_e": np.array([1.0, 1.0, 1.0, 0.3, 0.1]), "y_e": np.zeros(5),
        "u_demand": np.array([0.5, 1.5, 0.5, 0.5, 0.5]),   # 1 beyond
        "r_demand": np.array([0.1, 0.1, 0.1, 0.1, 3.0]),   # 1 beyond
        "u_a": 0.5 * one, "r_a": np.array([0.1, 0.1, 2.0, 0.1, 0.1]),
        "r_a_applied": np.array([0.1, 0.1, 0.1, 0.2, 0.04]),
        # r at the next sample answers r_a held from this one
        "r_a_true": np.array([0.0, 0.0, 0.0, 0.3, 0.1]),
        "Lambda_r": np.array([1.0, 1.0, 1.0, 0.4, 9.0]),
    }
    stop = mc.DivergenceError("stopped", time=4.0, signal="u_demand")
    response = mc.SimulationResponse(
        t, np.vstack(list(signals.values())), output_labels=list(signals),
        issiso=False, divergence=stop, extra={
            "robot": SimpleNamespace(max_speed=1.0, max_turn_rate=2.0),
            "flipped": False})
    row = study.husky_metrics(response)
    assert row["late_error"] == pytest.approx((0.3 + 0.1) / 2)
    assert row["at_limit"] == pytest.approx(3 / 5)  # demand x2, command x1
    assert row["peak_u"] == 1.5 and row["peak_r"] == 3.0
    # only t = 3 counts (t = 4 has no next sample): 0.1 / 0.2
    assert row["measured_efficiency"] == pytest.approx(0.5)
    assert row["learned_efficiency"] == pytest.approx(0.4)
    assert row["efficiency_tracking"] == pytest.approx(0.2)
    assert row["diverged"] and not row["flipped"]
