"""`twr.simulate` with many scenarios: the batch behind the same call.

Each run of the batch is integrated as if alone, by the same method at
the same tolerances, so run i of ``twr.simulate([s0, s1, ...])`` is
``twr.simulate(s_i)`` to the last digit on the same engine; the options
of a sampled run, the python-control engine and an empty or foreign
sequence are refused, naming the argument.
"""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr

PAPER = twr.paper_scenario()
RUNS = [PAPER.replace(posture_a=(0.2, 3.0, psi)) for psi in (0.0, 1.0)]
LABELS = ("x_e", "y_e", "psi_e", "u_a", "r_a")


def _largest_difference(a, b):
    return max(np.max(np.abs(np.asarray(a.outputs[k])
                             - np.asarray(b.outputs[k]))) for k in LABELS)


@pytest.mark.parametrize("many", [list, tuple])
def test_each_run_is_the_run_alone(many):
    batch = twr.simulate(many(RUNS), horizon=2.0, engine="generated")
    assert isinstance(batch, twr.batch.BatchResponse) and len(batch) == 2
    for i, scenario in enumerate(RUNS):
        alone = twr.simulate(scenario, horizon=2.0)
        run = batch.response(i)
        np.testing.assert_array_equal(run.time, alone.time)
        assert _largest_difference(run, alone) < 1e-12
    # the two starts differ, so the runs do too
    assert _largest_difference(batch.response(0), batch.response(1)) > 0.1


def test_one_controller_per_scenario():
    batch = twr.simulate(RUNS, horizon=1.0, engine="generated",
                         controller=["mrac", "lqr"])
    lqr = twr.simulate(RUNS[1], horizon=1.0, controller="lqr")
    assert _largest_difference(batch.response(1), lqr) < 1e-12
    assert "mrac_K1[0,0]" in batch.response(0).state_labels
    assert "mrac_K1[0,0]" not in batch.response(1).state_labels


def test_the_tolerances_are_those_given_here():
    loose = twr.simulate(RUNS[:1], horizon=2.0, engine="generated",
                         rtol=1e-3, atol=1e-6).response(0)
    alone = twr.simulate(RUNS[0], horizon=2.0, rtol=1e-3, atol=1e-6)
    assert _largest_difference(loose, alone) < 1e-12
    tight = twr.simulate(RUNS[0], horizon=2.0)
    assert _largest_difference(loose, tight) > 1e-9     # not the default's


@pytest.mark.parametrize("option, value", [
    ("sample_time", 0.1), ("quantization", (0.01, 0.01, 0.01)),
    ("discretization", "zoh"), ("delay", 1)])
def test_a_sampled_option_is_refused_naming_it(option, value):
    with pytest.raises(ValueError, match=f"^{option}: the batch of many "
                                         "scenarios integrates continuous"):
        twr.simulate(RUNS, horizon=1.0, **{option: value})


def test_the_python_engine_is_refused_with_where_it_runs():
    with pytest.raises(ValueError, match="^engine: twr.simulate with many "
                       "scenarios runs one of 'auto', .*got 'python'; "
                       "python-control runs one scenario at a time"):
        twr.simulate(RUNS, horizon=1.0, engine="python")


def test_an_empty_or_foreign_sequence_is_refused():
    with pytest.raises(ValueError, match="^scenario: an empty sequence"):
        twr.simulate([], horizon=1.0)
    with pytest.raises(TypeError, match=r"^scenario\[1\]: expected a "
                                        "Scenario, got int"):
        twr.simulate([PAPER, 3], horizon=1.0)
    with pytest.raises(ValueError, match="^horizon"):
        twr.simulate(RUNS, horizon=-1.0)


def test_each_run_is_checked_against_the_time_budget():
    noisy = PAPER.replace(robot=twr.RobotOptions(noise_std=0.01,
                                                 noise_spacing=1e-6))
    with pytest.raises(ValueError, match="^noise_spacing: 1e-06 s over "
                                         "horizon = 30 s gives 3e\\+07"):
        twr.simulate([PAPER, noisy], engine="generated")


def test_one_scenario_keeps_the_python_engine():
    assert twr.simulate(PAPER, horizon=0.5).engine == "python"
    with pytest.raises(ValueError, match="^engine: twr.simulate runs"):
        twr.simulate(PAPER, horizon=0.5, engine="auto")
