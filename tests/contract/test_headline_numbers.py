"""The headline numbers of README.md are the ones the package gives.

Each test reads a number from the README's text (a regular expression on
the sentence that states it, so rewording the sentence without the
number, or changing the package without the README, fails here) and
computes it with the package (helpers in tests/_headline.py). A number
written with d decimals must agree to half a unit of its last digit.
Checked where they are already computed, so that no simulation runs
twice: the examples' 17.76 s and 4.58 s in tests/contract/test_readme.py, wing
rock's 0.517 -> 0.040 in tests/examples/test_wing_rock.py, concurrent learning's
0.65 -> 3.9e-4 in tests/blocks/test_concurrent.py.

Left out because they need minutes: the Rohrs runs that stay bounded
over 100 s (about 30 s each; tests/examples/test_rohrs.py runs two of them), and
the whole sample-time grid (only the two cells the README names run
here). Speed ratios and the step cost are benchmark numbers: the README
must quote benchmarks/README.md and benchmarks/results/step_cost.md, not
a timing taken in a test.
"""

import re

import pytest

from _headline import NUMBER, ROOT, assert_as_written, written

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.studies.uncertainty import uncertainty_grid
from mrac_control.examples import simulate_rohrs

SCENARIOS = ("paper", "line", "circle_far", "circle_reversed")
FAST = ("place", "kanayama")


@pytest.fixture(scope="module")
def comparison():
    """The four controllers on the four scenarios (about 20 s)."""
    frame = twr.studies.compare(("mrac", "lqr", "place", "kanayama"), SCENARIOS)
    return frame.set_index(["scenario", "controller"])


def column(frame, name, controllers):
    return frame[name][frame.index.get_level_values(1).isin(controllers)]


def test_the_paper_reproduced(comparison):
    mm, settle = written(r"# mm off after 30 s, within 5 cm from # s on")
    assert_as_written(mm, 1e3 * comparison.loc[("paper", "mrac"), "final_position"])
    assert_as_written(settle, comparison.loc[("paper", "mrac"), "settling_time"])


def test_mrac_against_the_baselines(comparison):
    settle = comparison["settling_time"].unstack()
    assert settle.notna().all().all()                      # all reach 5 cm
    assert (settle.idxmax(axis=1) == "mrac").all()         # MRAC the slowest
    low, high, reversed_start = written(
        r"the slowest on each scenario \(#-# s; # s from the reversed start\)")
    others = settle["mrac"].drop("circle_reversed")
    assert_as_written(low, others.min())
    assert_as_written(high, others.max())
    assert_as_written(reversed_start, settle.loc["circle_reversed", "mrac"])
    (turn,) = written(r"the gentlest \(turn rate below # rad/s\)")
    assert column(comparison, "peak_r_a", ["mrac"]).max() < float(turn)
    fewest, most, rate_low, rate_high = written(
        r"pole placement and Kanayama are #-#x faster but need #-# rad/s")
    ratios = settle[list(FAST)].rdiv(settle["mrac"], axis=0)
    assert_as_written(fewest, ratios.min().min())
    assert_as_written(most, ratios.max().max())
    rates = column(comparison, "peak_r_a", FAST)
    assert_as_written(rate_low, rates.min())
    assert_as_written(rate_high, rates.max())
    lqr_low, lqr_high, lqr_rate = written(
        r"LQR is the best compromise \(#-# s, at most # rad/s, least effort\)")
    assert_as_written(lqr_low, settle["lqr"].min())
    assert_as_written(lqr_high, settle["lqr"].max())
    assert_as_written(lqr_rate, column(comparison, "peak_r_a", ["lqr"]).max())
    effort = comparison["control_effort"].unstack()
    assert (effort.idxmin(axis=1) == "lqr").all()


def test_rohrs_ideal_law_diverges():
    (when,) = written(r"the ideal law diverges at # s")
    response = simulate_rohrs(100.0, guards=mc.Guards(
        gain_bound=100.0, bounds={"y": 100.0}, on_divergence="flag"))
    assert response.diverged
    assert_as_written(when, response.divergence.time)


def test_the_slip_step_iae():
    (iae,) = written(r"smallest IAE after a slip step, # m s")
    case = "step slip 0.5 @ 10"
    frame = twr.studies.uncertainty_study(["mrac_matched_bias"],
                                       {case: uncertainty_grid()[case]}, horizon=30.0)
    assert_as_written(iae, frame["iae_after"].iloc[0])


def test_the_sample_times_named():
    mrac_ts, place_ts = written(
        r"MRAC still converges at Ts = # s, pole placement only up to # s")
    mrac = twr.studies.sample_time_study(controllers=["mrac"],
                                      sample_times=[float(mrac_ts)])
    assert mrac.table["converged"].all()
    place = twr.studies.sample_time_study(
        controllers=["place"], sample_times=[float(place_ts), 0.04])
    assert place.table["converged"].tolist() == [True, False]


def _benchmark_figure(name):
    text = (ROOT / "benchmarks" / "README.md").read_text()
    return float(re.search(rf"\| {name} \| {NUMBER} \|", text).group(1))


def test_speed_ratios_quote_the_latest_benchmark_table():
    fused, monte_carlo = written(
        r"fused loop runs within #x of a hand-written right-hand side, and a "
        r"realistic Monte Carlo is #x faster")
    assert_as_written(fused, _benchmark_figure("fused_direct_over_handwritten"))
    assert_as_written(monte_carlo,
                      _benchmark_figure("monte_carlo_speedup_over_loop"))


def test_step_cost_quotes_the_benchmark():
    euler, trapezoidal = written(
        r"one MRAC `TrackingController.step` costs #-# us of CPU")
    table = (ROOT / "benchmarks" / "results" / "step_cost.md").read_text()
    # columns: best wall, median wall, best CPU [us/step]
    best = {rule: float(cpu) for rule, _, _, cpu in re.findall(
        rf"^\| mrac \| (\w+) \| {NUMBER} \| {NUMBER} \| {NUMBER} \|",
        table, re.M)}
    assert_as_written(euler, best["euler"])
    assert_as_written(trapezoidal, best["trapezoidal"])
