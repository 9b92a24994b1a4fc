"""The physics study (`mrac_control.twr.studies.physics_study`) and its CLI.

The metrics are checked on a response built by hand, whose errors,
limits and efficiencies are known in closed form; the target and the
engines' comparison on hand-made tables; the paths' scaling against the
figure eight's peak speed, omega sqrt(a^2 + 4 b^2); the runs themselves
on short smoke runs of both engines, and the command line on robots
written inside the test (a URDF and an MJCF file).
"""

import json
import math
import types

import numpy as np
import pandas as pd
import pytest

from mrac_control.cli import main
from mrac_control.twr.studies import physics_study as ps


def fake_response(n=401, horizon=4.0, lambda_r=True, diverged=False):
    """A physics response whose numbers are known by construction."""
    t = np.linspace(0.0, horizon, n)
    outputs = {
        "x_e": 0.006 * t, "y_e": 0.008 * t,            # d = 0.01 t
        "u_demand": np.where(t < 1.0, 2.0, 0.5),       # beyond 1 m/s for t < 1
        "r_demand": np.full(n, 0.2), "u_a": np.full(n, 0.5),
        "r_a": np.full(n, 0.2), "r_a_applied": np.full(n, 0.2),
        "r_a_true": np.full(n, 0.08),                  # eta = 0.4
        "tilt": 0.01 * np.sin(t),
    }
    labels = list(outputs)
    if lambda_r:
        outputs["Lambda_r"] = np.full(n, 0.5)
        labels.append("Lambda_r")
    geometry = types.SimpleNamespace(max_speed=1.0, max_turn_rate=2.0)
    return types.SimpleNamespace(
        time=t, outputs=outputs, output_labels=labels, diverged=diverged,
        info={"geometry": geometry, "flipped": False})


def test_metrics_of_a_response_known_by_construction():
    m = ps.physics_metrics(fake_response())
    t = np.linspace(0.0, 4.0, 401)
    late = t[t >= 3.0]
    assert m["late_error"] == pytest.approx(0.01 * late.mean(), rel=1e-12)
    assert m["late_max_error"] == pytest.approx(0.04, rel=1e-12)
    # int_0^4 0.01 t dt = 0.005 * 16, exact for the trapezoidal rule
    assert m["iae"] == pytest.approx(0.08, rel=1e-12)
    # t < 1 is 100 of the 401 samples
    assert m["at_limit"] == pytest.approx(100 / 401)
    assert m["max_tilt"] == pytest.approx(0.01 * math.sin(math.pi / 2),
                                          rel=1e-4)
    assert m["measured_efficiency"] == pytest.approx(0.4)
    assert m["learned_efficiency"] == pytest.approx(0.5)
    assert m["efficiency_tracking"] == pytest.approx(0.25)
    assert m["flipped"] is False and m["diverged"] is False


def test_metrics_without_a_learned_efficiency_or_turn():
    response = fake_response(lambda_r=False)
    m = ps.physics_metrics(response, late_fraction=1.0)
    assert math.isnan(m["learned_efficiency"])
    assert m["late_error"] == pytest.approx(0.02, rel=1e-12)
    response.outputs["r_a_applied"][:] = 0.01       # below the turn floor
    assert math.isnan(ps.physics_metrics(response)["measured_efficiency"])
    with pytest.raises(ValueError, match="late_fraction"):
        ps.physics_metrics(response, late_fraction=1.5)


def test_paths_scale_with_the_robots_limit():
    for v in (0.5, 1.0, 2.0):
        circle = ps.study_trajectory(ps.STUDY_CASES["circle"], v)
        assert circle.speed(3.0) == pytest.approx(0.8 * v)
        assert circle.yaw_rate(3.0) == pytest.approx(0.8 * v / 4.0)
        cw = ps.study_trajectory(ps.STUDY_CASES["circle-cw"], v)
        assert cw.yaw_rate(3.0) == pytest.approx(-0.8 * v / 4.0)
        eight = ps.study_trajectory(ps.STUDY_CASES["figure-eight"], v)
        times = np.linspace(0.0, 40.0 / v, 4001)
        peak = 2 * math.pi * v / 40.0 * math.sqrt(4.0 ** 2 + 4 * 2.0 ** 2)
        assert np.max(eight.speed(times)) == pytest.approx(peak, rel=1e-6)
        assert peak / v == pytest.approx(0.889, abs=5e-4)


def test_cases_are_checked_and_the_payload_resolved():
    case = ps.STUDY_CASES["payload"]
    assert case.payload_of("husky", 50.0) == 40.0
    assert case.payload_of("caster_robot", 6.0) == pytest.approx(1.8)
    assert ps.STUDY_CASES["circle"].payload_of("husky", 50.0) == 0.0
    for bad, match in (({"path": "square"}, "path"),
                       ({"payload": -1.0}, "payload"),
                       ({"friction_time": 1.0}, "friction_time"),
                       ({"noise": (0.0, -0.1, 0.0)}, "noise"),
                       ({"noise": (0.0, 0.0)}, "noise")):
        with pytest.raises((ValueError, TypeError), match=match):
            ps.StudyCase(**bad)
    with pytest.raises(TypeError, match="clockwise"):
        ps.StudyCase(clockwise=1)


def _rows(values):
    return pd.DataFrame([
        {"robot": "r", "engine": "bullet", "controller": c, "inner_loop": i,
         "case": case, "late_max_error": e, "diverged": d,
         "converged": np.nan}
        for c, i, case, e, d in values])


def test_target_judges_the_family_against_the_best_static_law():
    table = _rows([
        ("kanayama_i", "pi", "a", 0.004, False),
        ("kanayama", "none", "a", 0.002, True),      # diverged: not counted
        ("mrac", "pi", "a", 0.0059, False),
        ("mrac_bias", "none", "a", 0.03, False),
        ("kanayama_i", "pi", "b", 0.0004, False),     # floor 0.1 cm applies
        ("mrac", "pi", "b", 0.0009, False),
        ("place", "none", "c", 0.02, False),          # target 1 cm applies
        ("mrac", "none", "c", 0.012, False)])
    report = ps.target_table(table).set_index("case")
    assert report.loc["a", "best_static"] == "kanayama_i+pi"
    assert report.loc["a", "allowed"] == pytest.approx(0.006)
    assert bool(report.loc["a", "met"])
    assert report.loc["b", "allowed"] == pytest.approx(0.001)
    assert bool(report.loc["b", "met"])
    assert report.loc["c", "allowed"] == pytest.approx(0.01)
    assert not bool(report.loc["c", "met"])
    assert report.loc["c", "missed_by"] == pytest.approx(1.2)


def test_unconverged_runs_do_not_count():
    table = _rows([("kanayama", "none", "a", 0.001, False),
                   ("mrac", "none", "a", 0.002, False)])
    table["converged"] = [False, True]
    assert ps.target_table(table).empty


def test_engines_side_by_side_flag_a_factor_of_two():
    table = pd.concat([_rows([("mrac", "pi", "a", 0.01, False)]),
                       _rows([("mrac", "pi", "a", 0.025, False)])
                       .assign(engine="mujoco")])
    wide = ps.side_by_side(table)
    assert wide.loc[0, "bullet"] == 0.01 and wide.loc[0, "mujoco"] == 0.025
    assert wide.loc[0, "ratio"] == pytest.approx(2.5)
    assert bool(wide.loc[0, "differs"])
    # below a millimetre two errors do not differ
    small = table.assign(late_max_error=[0.0002, 0.0009])
    assert ps.side_by_side(small).loc[0, "ratio"] == 1.0
    floored = table.assign(late_max_error=[0.0002, 0.0025])
    assert ps.side_by_side(floored).loc[0, "ratio"] == pytest.approx(2.5)


def test_convergence_is_within_a_fifth_or_a_millimetre():
    row = {"late_max_error": 0.010, "diverged": False}
    assert ps._converged(row, {"late_max_error": 0.0121, "diverged": False})
    assert not ps._converged(row, {"late_max_error": 0.013,
                                   "diverged": False})
    small = {"late_max_error": 0.0002, "diverged": False}
    assert ps._converged(small, {"late_max_error": 0.0011,
                                 "diverged": False})
    assert not ps._converged(row, {"late_max_error": 0.01, "diverged": True})


def test_the_study_refuses_bad_names():
    for kwargs, match in (({"engines": ["ode"]}, "engines"),
                          ({"robots": ["r2d2"]}, "robots"),
                          ({"controllers": ["mrac_saturation"]},
                           "mrac_saturation"),
                          ({"cases": ["moon"]}, "cases"),
                          ({"inner_loops": ["pd"]}, "inner_loops"),
                          ({"robots": [3]}, "robots"),
                          ({"engines": []}, "^engines: needs at least one name$"),
                          ({"controllers": ()},
                           "^controllers: needs at least one name$"),
                          ({"design_limits": {"hold": 1}},
                           "^design_limits: 'hold' is not a field"),
                          ({"design_limits": "outward"},
                           "^design_limits: expected a dict")):
        with pytest.raises((ValueError, TypeError), match=match):
            ps.physics_study(progress=False, **kwargs)


def test_the_study_builds_its_controllers_for_the_limits_asked():
    pytest.importorskip("mujoco")
    from mrac_control.twr.physics import run as physics_run
    built = []
    real = physics_run.TrackingController

    def recording(scenario, *args, **kwargs):
        built.append(scenario.limits)
        return real(scenario, *args, **kwargs)
    import unittest.mock
    with unittest.mock.patch.object(physics_run, "TrackingController",
                                    recording):
        ps.physics_study(["caster"], ["mujoco"], ["mrac"], ["circle"],
                         horizon=0.1, inner_loops=["none"], progress=False,
                         design_limits={"hold_gains": "outward"})
    (limits,) = built
    caster = ps._robot("caster")
    from mrac_control.twr.physics import robot_geometry
    geometry = robot_geometry(caster, "mujoco")
    assert limits.hold_gains == "outward"
    assert (limits.speed, limits.turn_rate) == pytest.approx(
        (geometry.max_speed, geometry.max_turn_rate))


@pytest.mark.parametrize("engine", ["bullet", "mujoco"])
def test_smoke_run_on_each_engine(engine):
    pytest.importorskip("pybullet" if engine == "bullet" else "mujoco")
    table = ps.physics_study(["caster"], [engine], ["kanayama"],
                             ["circle", "friction-halved"], horizon=1.0,
                             inner_loops=["none"], check_convergence=True,
                             progress=False)
    assert list(table["case"]) == ["circle", "friction-halved"]
    assert set(table["engine"]) == {engine}
    assert table["robot"].tolist() == ["caster_robot"] * 2
    # the engine's default step, or the largest one below it that divides
    # the sample time: 0.02 / ceil(0.02 * 240) = 4 ms, 0.02 / 80
    default = {"bullet": 1.0 / 240.0, "mujoco": 2.5e-4}[engine]
    step = 0.02 / math.ceil(0.02 / default - 1e-9)
    assert table["time_step"].tolist() == pytest.approx([step, step])
    assert table["converged"].dtype == bool
    assert not table["diverged"].any() and not table["flipped"].any()
    # started 1 m off: after 1 s a controller at the limits is still off
    assert (table["late_max_error"] > 0.2).all()


URDF = """<robot name="mine">
 <link name="base"><inertial><mass value="2.0"/><inertia ixx="0.01" ixy="0"
  ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><origin
  xyz="-0.1 0 0.02"/><geometry><box size="0.25 0.2 0.04"/></geometry>
  </collision></link>
 <link name="l"><inertial><mass value="0.5"/><inertia ixx="0.0005" ixy="0"
  ixz="0" iyy="0.0009" iyz="0" izz="0.0005"/></inertial><collision><origin
  rpy="1.5708 0 0"/><geometry><cylinder radius="0.06" length="0.03"/>
  </geometry></collision></link>
 <link name="r"><inertial><mass value="0.5"/><inertia ixx="0.0005" ixy="0"
  ixz="0" iyy="0.0009" iyz="0" izz="0.0005"/></inertial><collision><origin
  rpy="1.5708 0 0"/><geometry><cylinder radius="0.06" length="0.03"/>
  </geometry></collision></link>
 <link name="skid"><contact><lateral_friction value="0"/></contact><inertial>
  <mass value="0.2"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001"
  iyz="0" izz="0.0001"/></inertial><collision><geometry><sphere
  radius="0.03"/></geometry></collision></link>
 <joint name="wl" type="continuous"><parent link="base"/><child link="l"/>
  <origin xyz="0 0.15 0"/><axis xyz="0 1 0"/>{limit}</joint>
 <joint name="wr" type="continuous"><parent link="base"/><child link="r"/>
  <origin xyz="0 -0.15 0"/><axis xyz="0 1 0"/>{limit}</joint>
 <joint name="s" type="fixed"><parent link="base"/><child link="skid"/>
  <origin xyz="-0.2 0 -0.03"/></joint>
</robot>"""

MJCF = """<mujoco>
  <worldbody>
    <body name="chassis" pos="0 0 0.1">
      <geom type="box" size="0.15 0.12 0.03" mass="3"/>
      <body name="left" pos="0 0.15 0">
        <joint name="wl" type="hinge" axis="0 1 0"/>
        <geom type="cylinder" size="0.1 0.02" euler="90 0 0" mass="0.4"/>
      </body>
      <body name="right" pos="0 -0.15 0">
        <joint name="wr" type="hinge" axis="0 1 0"/>
        <geom type="cylinder" size="0.1 0.02" euler="90 0 0" mass="0.4"/>
      </body>
      <geom type="sphere" size="0.03" pos="-0.12 0 -0.07" friction="0.001"
            mass="0.1"/>
    </body>
  </worldbody>
  <actuator>
    <velocity joint="wl" kv="1" ctrlrange="-8 8" forcerange="-1.5 1.5"/>
    <velocity joint="wr" kv="1" ctrlrange="-8 8" forcerange="-1.5 1.5"/>
  </actuator>
</mujoco>
"""


def _cli(capsys, *args):
    code = main(["physics", *args])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_runs_a_users_urdf_on_both_engines(tmp_path, capsys):
    pytest.importorskip("pybullet")
    pytest.importorskip("mujoco")
    path = tmp_path / "mine.urdf"
    path.write_text(URDF.format(limit='<limit effort="1.0" velocity="12.0"/>'))
    code, out, err = _cli(capsys, "--robot-file", str(path), "--engine",
                          "bullet", "mujoco", "--controller", "kanayama",
                          "--horizon", "0.5", "--json")
    assert code == 0, err
    rows = json.loads(out)["rows"]
    assert [(r["robot"], r["engine"]) for r in rows] == [
        ("mine", "bullet"), ("mine", "mujoco")]


def test_cli_runs_a_users_mjcf_on_mujoco(tmp_path, capsys):
    pytest.importorskip("mujoco")
    path = tmp_path / "robot.xml"
    path.write_text(MJCF)
    code, out, err = _cli(capsys, "--robot-file", str(path), "--engine",
                          "mujoco", "--controller", "kanayama", "--horizon",
                          "0.5", "--json")
    assert code == 0, err
    (row,) = json.loads(out)["rows"]
    assert row["robot"] == "robot" and row["engine"] == "mujoco"
    # an MJCF is MuJoCo's: Bullet refuses it by name, in one line
    code, out, err = _cli(capsys, "--robot-file", str(path), "--horizon",
                          "0.5")
    assert code == 2 and "robot.xml" in err and len(err.splitlines()) == 1


def test_cli_limits_of_a_model_without_them(tmp_path, capsys):
    pytest.importorskip("pybullet")
    path = tmp_path / "bare.urdf"
    path.write_text(URDF.format(limit=""))
    code, out, err = _cli(capsys, "--robot-file", str(path), "--controller",
                          "kanayama", "--horizon", "0.5")
    assert code == 2 and "max_speed" in err
    code, out, err = _cli(capsys, "--robot-file", str(path), "--max-speed",
                          "0.5", "--motor-torque", "1", "--controller",
                          "kanayama", "--horizon", "0.5", "--json")
    assert code == 0, err


def test_cli_refusals_name_their_flags(tmp_path, capsys):
    code, out, err = _cli(capsys, "--robot-file", str(tmp_path / "none.urdf"))
    assert code == 2 and "--robot-file" in err
    code, out, err = _cli(capsys, "--max-speed", "1.0")
    assert code == 2 and "--max-speed" in err


def test_cli_missing_extra_is_one_line(monkeypatch, capsys):
    from mrac_control.twr.physics import engines

    message = engines._missing("mujoco")
    monkeypatch.setattr(engines, "engine_available",
                        lambda engine: message if engine == "mujoco"
                        else None)
    import mrac_control.twr.physics as physics
    monkeypatch.setattr(physics, "engine_available", engines.engine_available)
    code, out, err = _cli(capsys, "--engine", "mujoco")
    assert code == 2
    assert err.strip() == f"mrac-twr physics: error: {message}"
    assert 'pip install "mrac_control[mujoco]"' in err
    assert 'pip install ".[mujoco]"' in err


@pytest.mark.parametrize("flag, value", [("off", False), ("all", True),
                                         ("outward", "outward")])
def test_cli_hold_gains_reaches_the_limits_the_laws_are_built_for(
        capsys, monkeypatch, flag, value):
    seen = {}

    def study(*args, **kwargs):
        seen.update(kwargs)
        return pd.DataFrame(columns=list(ps.STUDY_COLUMNS))
    monkeypatch.setattr(ps, "physics_study", study)
    pytest.importorskip("pybullet")
    code, out, err = _cli(capsys, "--robot", "caster", "--controller", "mrac",
                          "--horizon", "0.5", "--hold-gains", flag, "--json")
    assert code == 0, err
    assert seen["design_limits"] == {"hold_gains": value}
    with pytest.raises(SystemExit) as refused:
        _cli(capsys, "--hold-gains", "some")
    assert refused.value.code == 2
    assert "--hold-gains: invalid choice: 'some'" in capsys.readouterr().err
