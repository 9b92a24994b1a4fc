"""Every run ends (issue 20, item 6).

Three runs that used to grind for minutes: a noise grid of 1e-6 s, an
inner velocity loop of bandwidth 1e6 rad/s and a sample time of 1e-5 s
on the paper's scenario. Where the cost follows from the set-up they
are refused up front, naming the argument; the counts in the messages
are worked out here by hand. On the compiled batch, whose steps are
cheap, the step budget stops such runs with ``reason='steps'``.
"""

import re

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.run_cost import (EXPLICIT_STABILITY, MAX_SAMPLES,
                                       check_run_cost)
from mrac_control.twr.sampled import simulate_sampled

PAPER = twr.paper_scenario()
NOISY = PAPER.replace(robot=twr.RobotOptions(noise_std=0.01, noise_spacing=1e-6))
STIFF = PAPER.replace(robot=twr.DynamicRobot(bandwidth=1e6))
STIFF_MRAC = PAPER.replace(robot=twr.DynamicRobot(bandwidth=1e6,
                                                  inner="mrac"))


@pytest.mark.parametrize("engine", ["python", "generated", "compiled"])
def test_a_noise_grid_finer_than_the_output_limit_is_refused(engine):
    # 30 s / 1e-6 s = 3e7 samples a channel > 1e7 (MAX_OUTPUT_POINTS)
    with pytest.raises(ValueError, match="^noise_spacing: 1e-06 s over horizon = 30 s "
                                         "gives 3e\\+07 noise samples"):
        twr.simulate(NOISY, engine=engine)
    with pytest.raises(ValueError, match="^noise_spacing"):
        twr.simulate(NOISY, sample_time=0.01)


@pytest.mark.parametrize("scenario", [STIFF, STIFF_MRAC], ids=["pi", "mrac"])
@pytest.mark.parametrize("engine", ["python", "generated", "compiled"])
def test_a_stiff_inner_loop_is_refused_for_an_explicit_solver(scenario,
                                                              engine):
    # Dormand-Prince is stable for h * 1e6 <= 3.31: 30 * 1e6 / 3.31 steps
    steps = 30 * 1e6 / 3.31
    with pytest.raises(ValueError, match="^bandwidth: .* at least " +
                       re.escape(f"{steps:.3g} steps, more than max_steps "
                                 f"= 10,000")):
        twr.simulate(scenario, engine=engine)
    with pytest.raises(ValueError, match="^bandwidth"):
        twr.simulate(scenario, sample_time=0.01)


@pytest.mark.parametrize("engine", ["python", "generated", "compiled"])
def test_the_check_uses_the_method_the_engine_runs(engine):
    # every engine of twr.simulate runs solve_ivp with `method`: RK23
    # (Bogacki-Shampine, stable for h * 1e6 <= 2.51) needs 30 * 1e6 / 2.51
    # steps on each, not the 30 * 1e6 / 3.31 of RK45
    steps = 30 * 1e6 / 2.51
    with pytest.raises(ValueError, match="^bandwidth: .* explicit RK23 "
                       ".* at least " + re.escape(f"{steps:.3g} steps")):
        twr.simulate(STIFF, engine=engine, method="RK23")


def test_the_stability_limits_of_the_explicit_methods():
    # the real-axis extent of |R(z)| <= 1, R the method's stability
    # polynomial: 1 + z + z^2/2 + ... (+ z^5/120 + z^6/600 for DP5)
    def extent(coefficients):
        z = -np.linspace(0.01, 8, 80_000)
        r = np.polyval(coefficients[::-1], z)
        return z[np.argmax(np.abs(r) > 1)] * -1

    dp5 = [1, 1, 1 / 2, 1 / 6, 1 / 24, 1 / 120, 1 / 600]
    bs3 = [1, 1, 1 / 2, 1 / 6]
    assert extent(dp5) == pytest.approx(EXPLICIT_STABILITY["RK45"], abs=0.01)
    assert extent(bs3) == pytest.approx(EXPLICIT_STABILITY["RK23"], abs=0.01)


def test_a_stiff_inner_loop_within_the_budget_or_implicit_is_not_refused():
    # 0.03 s * 1e6 / 3.31 = 9,063 steps <= 10,000: allowed
    check_run_cost(STIFF, 0.03)
    with pytest.raises(ValueError, match="^bandwidth"):
        check_run_cost(STIFF, 0.034)               # 10,272 steps
    check_run_cost(STIFF, 30.0, method="Radau")
    check_run_cost(STIFF, 30.0, max_steps=None)


def test_a_sampled_run_of_too_many_samples_is_refused():
    # 30 s / 1e-5 s = 3e6 samples > MAX_SAMPLES
    assert 30 / 1e-5 > MAX_SAMPLES
    with pytest.raises(ValueError, match="^sample_time: 1e-05 s over horizon = 30 "
                                         "s gives 3e\\+06 samples"):
        twr.simulate(PAPER, sample_time=1e-5)
    with pytest.raises(ValueError, match="^sample_time"):
        simulate_sampled(PAPER, sample_time=1e-5)


def test_the_batch_stops_stiff_and_noisy_runs_on_their_step_budget():
    # the compiled batch's steps are cheap: its budget ends these runs
    # at once (a diverged run of a sweep, not a refused sweep). A noise
    # grid of 1e-5 s (3e6 samples <= 1e7) is not refused anywhere.
    noisy = PAPER.replace(robot=twr.RobotOptions(noise_std=0.01,
                                                 noise_spacing=1e-5))
    check_run_cost(noisy, 30.0)
    batch = twr.batch.simulate_batch(
        [STIFF, noisy], horizon=1.0,
        guards=mc.Guards(max_steps=500, on_divergence="flag"))
    for run in range(2):
        error = batch.divergence(run)
        assert error is not None and error.reason == "steps"
        assert "budget of 500 solver steps" in str(error)


@pytest.mark.parametrize("limit", [-1.0, 0.0, float("nan")])
def test_a_time_limit_that_is_not_a_positive_number_is_refused(limit):
    with pytest.raises(ValueError, match="^time_limit"):
        twr.simulate(PAPER, horizon=0.1, time_limit=limit)
    with pytest.raises(ValueError, match="^time_limit"):
        twr.simulate([PAPER], horizon=0.1, engine="generated",
                     time_limit=limit)
