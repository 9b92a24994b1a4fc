"""A physics run estimates its samples and physics steps before the
engine starts and refuses a run beyond its ``time_limit`` (issue 30,
item 7): ``mrac-twr bullet --sample-time 1e-6`` asked for 4e7 samples.
"""

import pytest

from mrac_control import twr
from mrac_control._budget import (PHYSICS_SAMPLE_COST, PHYSICS_STEP_COST,
                                  TimeBudgetError)
from mrac_control.cli import main
from mrac_control.twr.physics import run as run_module

pytest.importorskip("pybullet")


@pytest.fixture
def no_world(monkeypatch):
    """An engine whose world fails when created: nothing may start."""
    real = run_module.engine_world

    def world_of(engine):
        class NoWorld:
            DEFAULT_TIME_STEP = real(engine).DEFAULT_TIME_STEP

            def __init__(self, *args, **kwargs):
                raise AssertionError("the engine started before the cost "
                                     "was checked")
        return NoWorld

    monkeypatch.setattr(run_module, "engine_world", world_of)


def test_a_physics_run_of_1e_6_s_samples_is_refused(no_world):
    # 40 / 1e-6 = 4e7 samples, one physics step each (1e-6 s is below the
    # engine's step): 4e7 x (100 + 80) us = 7,200 s = 2 h
    with pytest.raises(TimeBudgetError, match=r"^sample_time: 1e-06 s over "
                       r"horizon = 40 s gives 4e\+07 samples of 1 bullet "
                       r"physics step\(s\) each, which would take at least "
                       r"about 2 h") as info:
        twr.physics.simulate_physics("kanayama", twr.circle(radius=4.0, speed=0.8), 40.0,
                                     sample_time=1e-6)
    err = info.value
    assert err.steps == pytest.approx(40 / 1e-6)
    assert err.estimate == pytest.approx(
        4e7 * (PHYSICS_SAMPLE_COST + PHYSICS_STEP_COST["bullet"]))


def test_the_samples_count_their_physics_steps(no_world):
    # 0.02 s samples of 4 steps of 5 ms: 100 s / 0.02 = 5,000 samples x
    # (100 + 4 x 80) us = 2.1 s > 1 s
    with pytest.raises(TimeBudgetError, match="5e\\+03 samples of 4 bullet"
                       ) as info:
        twr.physics.simulate_physics(
            "kanayama", twr.circle(radius=4.0, speed=0.8), 100.0, sample_time=0.02,
            options=twr.physics.PhysicsOptions(time_step=0.005),
            time_limit=1.0)
    assert info.value.estimate == pytest.approx(5000 * (1e-4 + 4 * 8e-5))


def test_the_bullet_cli_refuses_1e_6_s_naming_its_flags(no_world, capsys):
    assert main(["bullet", "--sample-time", "1e-6", "--controller",
                 "kanayama", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("mrac-twr bullet: error: --sample-time: 1e-06 s "
                          "over --horizon = 40 s gives 4e+07 samples")
    assert "time_limit" not in err
