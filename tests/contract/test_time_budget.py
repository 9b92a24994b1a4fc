"""No hang (issue 30, item 7): every run estimates its cost before it
starts -- its steps from the horizon and the sample time or noise
spacing, times the cost of one step -- and refuses, with the estimate,
a run beyond its ``time_limit``, as a batch refuses one beyond its
``memory_limit``. The step counts are worked out here by hand (horizon
/ step); that nothing started is checked by making the first expensive
call fail, not by a clock.
"""

import importlib

import pytest

from mrac_control import _budget as budget
from mrac_control import twr
from mrac_control._budget import TimeBudgetError
from mrac_control.cli import main

sampled_module = importlib.import_module("mrac_control.twr.sampled")
simulate_module = importlib.import_module("mrac_control.twr.simulate")

PAPER = twr.paper_scenario()                      # horizon 30 s


@pytest.fixture
def nothing_runs(monkeypatch):
    """Make building any loop fail: a refusal must come before it."""
    def started(*args, **kwargs):
        raise AssertionError("the run started before its cost was checked")

    monkeypatch.setattr(sampled_module, "sampled_loop", started)
    monkeypatch.setattr(simulate_module, "build_loop", started)


def test_the_estimate_is_steps_times_the_cost_of_a_step():
    assert budget.check_time(100, 0.5, 60.0, "x", "w", "a") == 50.0
    with pytest.raises(TimeBudgetError) as info:
        budget.check_time(200, 0.5, 60.0, "sample_time", "200 samples",
                          "raise sample_time", unit="sample")
    err = info.value
    assert (err.steps, err.estimate, err.limit) == (200, 100.0, 60.0)
    assert str(err) == ("sample_time: 200 samples, which would take at least "
                        "about 1.7 min (500 ms a sample), over the time limit "
                        "of 1 min (time_limit = 60 s); raise sample_time, or "
                        "pass a larger time_limit")
    assert isinstance(err, ValueError)
    assert budget.as_time_limit(None) == budget.DEFAULT_TIME_LIMIT == 600.0
    with pytest.raises(ValueError, match="^time_limit: must be > 0"):
        budget.as_time_limit(-1.0)
    assert [budget.format_seconds(s) for s in (42, 750, 7200, 2e5)] == [
        "42 s", "12 min", "2 h", "2.3 days"]


def test_a_sampled_run_of_30_s_at_1e_5_s_is_refused_with_its_count(
        nothing_runs):
    # 30 / 1e-5 = 3,000,000 samples at 1 ms each: 3,000 s = 50 min > 600 s
    with pytest.raises(TimeBudgetError, match=r"^sample_time: 1e-05 s over "
                       r"horizon = 30 s gives 3e\+06 samples .* about 50 min "
                       r"\(1 ms a sample\), over the time limit of 10 min"
                       ) as info:
        twr.simulate(PAPER, sample_time=1e-5)
    assert info.value.steps == pytest.approx(30 / 1e-5)
    assert info.value.estimate == pytest.approx(30 / 1e-5 * 1e-3)
    # 3 s: 300,000 samples, 300 s, within the default limit; not within 60 s
    with pytest.raises(TimeBudgetError, match=r"3e\+05 samples") as info:
        twr.simulate(PAPER, horizon=3.0, sample_time=1e-5, time_limit=60.0)
    assert info.value.steps == pytest.approx(3.0 / 1e-5)


def test_a_noise_grid_of_1e_6_s_is_refused_with_its_count(nothing_runs):
    # 5 / 1e-6 = 5e6 noise samples (under the 1e7 of the output grid) at
    # 150 us each on python-control: 750 s > 600 s
    noisy = PAPER.replace(robot=twr.RobotOptions(noise_std=0.01,
                                                 noise_spacing=1e-6))
    with pytest.raises(TimeBudgetError, match=r"^noise_spacing: 1e-06 s over "
                       r"horizon = 5 s gives 5e\+06 noise samples per channel"
                       r" .* 'python' engine, which would take at least about "
                       r"12 min \(150 us a noise sample\)") as info:
        twr.simulate(noisy, horizon=5.0)
    assert info.value.steps == pytest.approx(5 / 1e-6)
    # the compiled engine's samples cost 15 us: 75 s, within the limit
    # but not within 10 s
    with pytest.raises(TimeBudgetError, match="'compiled' engine"):
        twr.simulate(noisy, horizon=5.0, engine="compiled", time_limit=10.0)
    # and the default 30 s horizon is over the output grid's limit at once
    with pytest.raises(ValueError, match=r"^noise_spacing: .* 3e\+07 noise"):
        twr.simulate(noisy)


def test_a_run_within_its_time_limit_runs():
    # 1 / 0.05 = 20 samples: 20 ms estimated
    resp = twr.simulate(PAPER, horizon=1.0, sample_time=0.05, time_limit=0.1)
    assert not resp.diverged
    with pytest.raises(TimeBudgetError, match=r"^sample_time: .* 20 samples"):
        twr.simulate(PAPER, horizon=1.0, sample_time=0.05, time_limit=0.01)


def test_the_cli_refuses_the_runaway_sampled_run_naming_its_flags(
        nothing_runs, capsys):
    assert main(["paper", "--sample-time", "1e-5", "--json"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1
    assert err.startswith("mrac-twr paper: error: --sample-time: 1e-05 s over "
                          "--horizon = 30 s gives 3e+06 samples")
    assert "sample_time" not in err and "time_limit" not in err
