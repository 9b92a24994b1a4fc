"""No silent case (issue 30, item 7): inputs that used to be accepted
and ignored, or that ran to a meaningless result, are refused where they
enter, the message starting with the caller's argument name. The
numbers in the messages are worked out here by hand.
"""

import warnings

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.cli import main

PAPER = twr.paper_scenario()      # u_b = 2 m/s, r_b = 0.5 rad/s


# --- limits too small for the reference -----------------------------------

def test_a_reference_beyond_the_command_limits_is_refused():
    # the paper's robot B drives 2 m/s: a 0.5 m/s limit cannot follow it
    scenario = PAPER.replace(limits=twr.CommandLimits(speed=0.5, turn_rate=3))
    with pytest.raises(ValueError, match=r"^limits: robot B's speed reaches "
                                         r"2 \(at t = 0 s\), beyond the "
                                         r"limit 0.5"):
        twr.simulate(scenario, horizon=1.0)
    with pytest.raises(ValueError, match="^limits: robot B's yaw rate "
                                         "reaches 0.5 .* limit 0.2"):
        twr.simulate(PAPER.replace(limits=twr.CommandLimits(3.0, 0.2)),
                     horizon=1.0, sample_time=0.05)


def test_the_limits_check_is_check_feasibility_of_the_scenario():
    # robot B's path from its posture is the paper's circle of radius
    # u / r = 4 m about (0, 6): after half a lap (2 pi s) it is at (0, 10)
    report = twr.check_feasibility(PAPER, horizon=2 * np.pi, max_speed=1.0)
    assert not report and report.peaks["speed"] == pytest.approx(2.0)
    v = report.violations[0]
    assert v.start == pytest.approx((0.0, 2.0))
    assert v.end == pytest.approx((0.0, 10.0), abs=1e-4)


def test_a_reference_within_the_limits_runs():
    scenario = PAPER.replace(limits=twr.CommandLimits(2.5, 1.0))
    assert not twr.simulate(scenario, horizon=0.5).diverged


def test_wheels_too_slow_for_the_reference_warn_naming_max_wheel_speed():
    # (u +- b r / 2) / R = (2 + 0.4 * 0.5 / 2) / 0.1 = 21 rad/s > 5
    scenario = PAPER.replace(robot=twr.RobotOptions(max_wheel_speed=5.0))
    with pytest.warns(UserWarning, match="^max_wheel_speed: robot B's path "
                                         "needs wheel speeds up to 21 rad/s"):
        twr.simulate(scenario, horizon=0.2)


# --- discretization of a static controller ---------------------------------

@pytest.mark.parametrize("controller", ["kanayama", "place", "lqr", "mrac"])
def test_an_unknown_discretization_is_refused_for_every_controller(
        controller):
    with pytest.raises(ValueError, match=r"^discretization: unknown rule "
                       r"'simpson'; the sampled controllers support "
                       r"\['euler', 'trapezoidal'\]"):
        twr.simulate(PAPER, horizon=0.2, controller=controller,
                     sample_time=0.05, discretization="simpson")
    with pytest.raises(ValueError, match="^discretization: unknown rule"):
        twr.TrackingController(PAPER, 0.05, controller=controller,
                               discretization="simpson")


def test_a_known_discretization_of_a_static_law_changes_nothing():
    a, b = (twr.TrackingController(PAPER, 0.05, controller="kanayama",
                                   discretization=rule)
            for rule in ("euler", "trapezoidal"))
    reference = (0.0, 2.0, 0.0, 2.0, 0.5)
    assert a.step(0.0, (0.2, 3.0, 1.5), reference) == b.step(
        0.0, (0.2, 3.0, 1.5), reference)


# --- sample times longer than the horizon -----------------------------------

def test_a_sample_time_longer_than_the_horizon_is_refused():
    with pytest.raises(ValueError, match=r"^sample_time: 1e\+09 s is longer "
                                         r"than the scenario's horizon "
                                         r"\(30 s\)"):
        twr.TrackingController(PAPER, 1e9)
    with pytest.raises(ValueError, match=r"^sample_time: 2 s is longer than "
                                         r"the horizon \(1 s\)"):
        twr.simulate(PAPER, horizon=1.0, sample_time=2.0)


def test_the_cli_names_the_sample_time_flag(capsys):
    assert main(["paper", "--sample-time", "100", "--json"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mrac-twr paper: error: --sample-time: 100 s is "
                          "longer than the horizon (30 s)")


# --- absurd postures -----------------------------------------------------

@pytest.mark.parametrize("posture, reference, name", [
    ((1e200, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0, 0.0), "measured_posture"),
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 2e9, 0.0), "reference"),
    ((0.0, 0.0, -1e10), (0.0, 0.0, 0.0, 1.0, 0.0), "measured_posture")])
def test_a_posture_beyond_1e9_is_refused_and_leaves_the_state(
        posture, reference, name):
    controller = twr.TrackingController(PAPER, 0.05)
    before = controller.state
    with pytest.raises(ValueError, match=f"^{name}: an entry of magnitude "
                                         f".* is above 1e\\+09"):
        controller.step(0.0, posture, reference)
    assert controller.samples == 0
    for block, z in controller.state.items():
        np.testing.assert_array_equal(z, before[block])
    # within the bound it steps: 1e9 m away, commands of order 1e9
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u, r = controller.step(0.0, (1e9, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0, 0.0))
    assert np.isfinite([u, r]).all()


# --- a circle no robot can turn on ------------------------------------------

def test_a_circle_turning_faster_than_1e3_rad_per_s_is_refused():
    # v / rho = 1 / 1e-9 = 1e9 rad/s
    with pytest.raises(ValueError, match=r"^radius: 1e-09 m at speed 1 m/s "
                                         r"gives a turn rate of 1e\+09 rad/s,"
                                         r" above MAX_YAW_RATE = 1000"):
        twr.circle(radius=1e-9)
    # 1 / 1e-3 = 1e3 rad/s is the bound itself: allowed
    assert twr.circle(radius=1e-3).r_b(np.zeros(1))[0] == pytest.approx(1e3)
    with pytest.raises(ValueError, match="^radius: .* 1.25e\\+03 rad/s"):
        twr.circle(radius=2e-3, speed=2.5)


def test_a_figure_eight_turning_faster_than_1e3_rad_per_s_is_refused():
    # tops of the lobes: 4 sqrt(2) b w / a with a = 4, b = 2, w = 2 pi / T
    T = 1e-3
    peak = 4 * np.sqrt(2) * 2 * (2 * np.pi / T) / 4
    with pytest.raises(ValueError, match=f"^period: .* {peak:.3g}".replace(
            "+", r"\+")):
        twr.figure_eight(period=T)
    twr.figure_eight(period=30.0)


# --- a horizon shorter than one output step, at every door -------------------

@pytest.mark.parametrize("door", ["simulate", "sweep", "monte_carlo", "batch"])
def test_a_horizon_below_the_output_step_is_refused_at_every_door(door):
    # the paper's output step is 0.01 s; `paper` refuses 0.005 s, so do the
    # sweeps (they build their time grid before any run is compiled)
    run = {"simulate": lambda: twr.simulate(PAPER, horizon=0.005),
           "sweep": lambda: twr.sweeps.sweep({"posture_a": [(0, 0, 0)]},
                                             horizon=0.005),
           "monte_carlo": lambda: twr.sweeps.monte_carlo(2, seed=0,
                                                         horizon=0.005),
           "batch": lambda: twr.batch.simulate_batch([PAPER], horizon=0.005)}
    with pytest.raises(ValueError, match=r"^horizon: shorter than one output "
                                         r"step \(output_spacing = 0.01 s\), "
                                         r"got 0.005"):
        run[door]()


@pytest.mark.parametrize("command", [["paper"], ["sweep", "--n", "2"]])
def test_the_cli_refuses_the_short_horizon_naming_its_flag(command, capsys):
    assert main(command + ["--horizon", "0.005", "--json"]) == 2
    err = capsys.readouterr().err
    assert "error: --horizon: " in err and "0.005" in err
    assert "output_spacing" not in err and "horizon:" not in err.replace(
        "--horizon:", "")


# --- noise_spacing without noise_std ----------------------------------------

def test_a_noise_spacing_without_noise_std_is_refused():
    with pytest.raises(ValueError, match="^noise_spacing: 0.01 s given "
                                         "without noise_std"):
        twr.RobotOptions(noise_spacing=0.01)
    noisy = twr.RobotOptions(noise_std=0.01, noise_spacing=0.05)
    assert noisy.noise().spacing == 0.05
    assert twr.RobotOptions(noise_std=0.01).noise().spacing == 0.1
    # switching the noise off switches its spacing off too
    assert noisy.replace(noise_std=None, noise_spacing=None).noise() is None
    with pytest.raises(ValueError, match="^noise_spacing"):
        noisy.replace(noise_std=None)
