"""The digital tracking controller: simulate(sample_time=...), stepping."""

import json

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.metrics import tracking_summary

TS = 0.02


def replay(controller, samples):
    """Feed a controller what the sampled loop's controller read."""
    v = samples.inputs
    return np.array([controller.step(t, v[0:3, k], v[3:8, k])
                     for k, t in enumerate(samples.time)]).T


@pytest.mark.parametrize("name, rule", [("mrac", "euler"),
                                        ("mrac", "trapezoidal"),
                                        ("lqr", None), ("kanayama", None)])
def test_stepping_controller_equals_the_sampled_loop(name, rule):
    sc = twr.paper_scenario()
    resp = twr.simulate(sc, horizon=4.0, controller=name, sample_time=TS,
                        discretization=rule, delay=0.5,
                        quantization={"x_a": 1e-3, "psi_a": 1e-3})
    ctrl = twr.TrackingController(sc, TS, controller=name, discretization=rule)
    commands = replay(ctrl, resp.samples)
    np.testing.assert_allclose(commands, resp.samples.outputs[:2], rtol=0,
                               atol=1e-12)
    assert ctrl.samples == len(resp.samples.time) == 200
    if name == "mrac":
        K1 = np.array(ctrl.state["mrac"][:6]).reshape(2, 3)
        # the state after the last sample is one update past the response
        assert not np.allclose(K1, np.eye(2, 3))


def test_sampled_paper_run_is_close_to_the_continuous_one():
    sc = twr.paper_scenario()
    digital = tracking_summary(twr.simulate(sc, sample_time=0.005))
    analog = tracking_summary(twr.simulate(sc))
    assert abs(digital["settling_time"] - analog["settling_time"]) < 0.2
    np.testing.assert_allclose(digital["K1"], analog["K1"], atol=0.1)


def test_save_and_load_round_trip_exactly(tmp_path):
    sc = twr.paper_scenario()
    resp = twr.simulate(sc, horizon=2.0, sample_time=TS)
    first = twr.TrackingController(sc, TS)
    replay(first, resp.samples)
    path = tmp_path / "state.json"
    first.save(path)
    second = twr.TrackingController(sc, TS)
    second.load(path)
    assert second.samples == first.samples == 100
    for name, value in first.state.items():
        np.testing.assert_array_equal(second.state[name], value)
    # both continue identically
    v = resp.samples.inputs[:, 50]
    assert first.step(2.0, v[:3], v[3:8]) == second.step(2.0, v[:3], v[3:8])
    second.reset()
    assert second.samples == 0
    np.testing.assert_array_equal(second.state["mrac"][:6],
                                  np.eye(2, 3).ravel())


def corrupt(path, edit):
    content = json.loads(path.read_text())
    edit(content)
    path.write_text(json.dumps(content))


@pytest.mark.parametrize("edit, pattern", [
    (lambda c: c.update(format="other"), r"not a state file"),
    (lambda c: c["law"].update(sample_time=0.05), r"sample_time"),
    (lambda c: c["law"].update(discretization="trapezoidal"), r"discretization"),
    (lambda c: c["state"]["mrac"].pop(), r"state\['mrac'\]: expected 12"),
    (lambda c: c["state"]["mrac"].__setitem__(0, float("nan")), r"non-finite"),
    (lambda c: c.update(samples=-3), r"'samples' must be an integer"),
    (lambda c: c["state"].pop("refmodel"), r"'state' must hold"),
])
def test_load_checks_the_file(tmp_path, edit, pattern):
    sc = twr.paper_scenario()
    ctrl = twr.TrackingController(sc, TS)
    path = tmp_path / "state.json"
    ctrl.save(path)
    corrupt(path, edit)
    with pytest.raises(ValueError, match=r"^path: .*" + pattern):
        twr.TrackingController(sc, TS).load(path)


def test_load_refuses_the_state_of_another_law(tmp_path):
    sc = twr.paper_scenario()
    path = tmp_path / "state.json"
    twr.TrackingController(sc, TS).save(path)
    other = twr.TrackingController(sc.replace(Q=np.diag([1.0, 1, 1])), TS)
    with pytest.raises(ValueError, match=r"^path: .*computes differently"):
        other.load(path)
    path.write_text("{not json")
    with pytest.raises(ValueError, match=r"^path: cannot read"):
        other.load(path)


def test_sampling_options_need_a_sample_time():
    with pytest.raises(ValueError, match=r"^sample_time:"):
        twr.simulate(twr.paper_scenario(), horizon=1.0, delay=1)
    with pytest.raises(ValueError, match=r"^sample_time: must be > 0"):
        twr.simulate(twr.paper_scenario(), horizon=1.0, sample_time=-0.1)
    with pytest.raises(ValueError, match=r"^sample_time: must be > 0"):
        twr.TrackingController(twr.paper_scenario(), 0.0)
    with pytest.raises(TypeError, match=r"^source:"):
        twr.TrackingController("paper", TS)


def test_controller_blocks_source_and_realistic_robot():
    sc = twr.paper_scenario().replace(robot=twr.RobotOptions(
        max_wheel_speed=30.0, time_constant=0.05))
    resp = twr.simulate(sc, horizon=2.0, sample_time=TS)
    assert "w_R" in resp.output_labels and "u_a" in resp.output_labels
    blocks = twr.controller_blocks("mrac", sc)
    ctrl = twr.TrackingController(blocks, TS, reference=sc.r)
    np.testing.assert_allclose(replay(ctrl, resp.samples),
                               resp.samples.outputs[:2], atol=1e-12)


@pytest.mark.parametrize("key, value", [("dt", 0.02),
                                        ("discretization", "euler")])
def test_scenario_law_options_refuse_sampling_keywords(key, value):
    with pytest.raises(ValueError, match=rf"^law_options: '{key}' is not"):
        twr.paper_scenario().replace(law_options={key: value}).check()


def test_cli_paper_with_a_sample_time(tmp_path, capsys):
    from mrac_control.cli import main
    assert main(["paper", "--sample-time", "0.02", "--horizon", "2",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "sample time: 0.02 s (digital controller)" in out
    assert (tmp_path / "fig3_paths_Ts0.02.png").exists()    # its own name
    assert main(["paper", "--delay", "1", "--horizon", "2",
                 "--out", str(tmp_path)]) == 2
    assert "--sample-time: needed" in capsys.readouterr().err


def test_continuous_only_options_are_refused_with_a_sample_time():
    with pytest.raises(ValueError, match=r"^max_step: not used"):
        twr.simulate(twr.paper_scenario(), horizon=1.0, sample_time=TS,
                     max_step=0.01)
