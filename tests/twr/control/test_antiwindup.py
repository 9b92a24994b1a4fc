"""MRAC under actuator limits: the saturation-aware reference model."""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import gain_trajectories, twr
from mrac_control.twr.metrics import true_position_error
from mrac_control.twr.control.antiwindup import saturation_deficit

WOUND = twr.RobotOptions(max_wheel_speed=25.0, saturation="scale")


def test_deficit_is_command_minus_delivered_velocities(rng):
    block = saturation_deficit(0.1, 0.4)
    for _ in range(5):
        u_a, r_a, w_R, w_L = rng.normal(size=4) * [2, 1, 20, 20]
        u_s, r_s = 0.05 * (w_R + w_L), 0.1 * (w_R - w_L) / 0.4
        np.testing.assert_allclose(block.output(0, [], [u_a, r_a, w_R, w_L]),
                                   [u_a - u_s, r_a - r_s], rtol=1e-12)


def test_without_a_wheel_limit_it_is_the_papers_mrac():
    sc = twr.paper_scenario().replace(robot=twr.RobotOptions(), horizon=5.0)
    plain = twr.simulate(sc, rtol=1e-10, atol=1e-12)
    shielded = twr.simulate(sc, controller="mrac_saturation", rtol=1e-10,
                            atol=1e-12)
    np.testing.assert_allclose(shielded.states, plain.states, atol=1e-9)


def test_the_shielded_law_does_not_wind_up_and_tracks():
    """25 rad/s, scaled: the paper's law winds up, the shielded one not."""
    sc = twr.paper_scenario().replace(robot=WOUND, output_spacing=0.02)
    plain = twr.simulate(sc, guards=mc.Guards(on_divergence="flag"))
    assert plain.diverged and plain.divergence.reason == "windup"
    shielded = twr.simulate(sc, controller="mrac_saturation")
    K1, _ = gain_trajectories(shielded)
    assert np.abs(K1).max() < 10.0            # the paper's run: 4.5
    err = true_position_error(shielded)
    # measured: 0.9 cm at 30 s, at most 5.4 cm over 20-30 s (the wheels are
    # at their limit on the circle); the paper's law ends 8.3 m off
    assert err[-1] < 0.02 and err[shielded.time >= 20].max() < 0.1
    assert true_position_error(plain)[-1] > 1.0
    assert np.abs(shielded.outputs["w_R"]).max() <= 25.0 + 1e-9


def test_the_fast_paths_run_it():
    sc = twr.paper_scenario().replace(robot=WOUND, horizon=10.0)
    ref = twr.simulate(sc, controller="mrac_saturation", rtol=1e-10,
                       atol=1e-12)
    batch = twr.batch.simulate_batch(sc, controller="mrac_saturation")
    got = batch.response(0)
    assert list(got.state_labels) == list(ref.state_labels)
    np.testing.assert_allclose(got.states[:, -1], ref.states[:, -1],
                               atol=1e-5)


def test_bad_input():
    with pytest.raises(ValueError, match="^robot: 'mrac_saturation' needs"):
        twr.simulate(twr.paper_scenario(), controller="mrac_saturation",
                     horizon=1.0)
    with pytest.raises(ValueError, match="^robot: 'mrac_saturation' needs a "
                                         "realistic robot A .* got "
                                         "DynamicRobot"):
        twr.build_loop(twr.paper_scenario().replace(
            robot=twr.DynamicRobot()), "mrac_saturation")
    with pytest.raises(ValueError, match="^wheel_radius: must be > 0"):
        saturation_deficit(0.0, 0.4)
