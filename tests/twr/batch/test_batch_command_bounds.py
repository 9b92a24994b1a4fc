"""The batch and fused paths stop a run where `twr.simulate` stops it.

The scenario is built so that the stop time is known without running
anything: the law's gains start at zero and learn at 1e-9, so the
correction u is zero to ~1e-9 and the command is robot B's velocity,
u_a(t) = u_b(t) = 0.1 + 2 t (and r_a = r_b = 0). It reaches a velocity
bound of 5 at t = (5 - 0.1) / 2 = 2.45 s; with a wheel-speed limit of
3 rad/s and the default wheels (R = 0.1 m) the windup bound is 10 R w =
3 m/s (above u_a(0)), reached at t = (3 - 0.1) / 2 = 1.45 s, with the
wheels commanded 29 rad/s, past their limit: windup.
"""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import DivergenceError, twr
from mrac_control.kernel.jit import numba_available
from mrac_control.twr.batch import simulate_batch, simulate_fused

FLAG = mc.Guards(on_divergence="flag")
ENGINES = ["generated", pytest.param("compiled_dopri", marks=pytest.mark.skipif(
    not numba_available(), reason="numba is not installed"))]


def ramp(t):
    return 0.1 + 2.0 * np.asarray(t)


RAMP = twr.Scenario(u_b=ramp, r_b=0.0, K1_0=np.zeros((2, 3)),
                    K2_0=np.zeros((2, 3)), gamma_x=1e-9, gamma_r=1e-9,
                    horizon=4.0, robot=twr.RobotOptions())
CASES = {
    "bound": (RAMP, {"velocity_bound": 5.0}, (5.0 - 0.1) / 2),
    "windup": (RAMP.replace(robot=twr.RobotOptions(max_wheel_speed=3.0)),
               {}, (10 * 0.1 * 3.0 - 0.1) / 2),
}


def check_stop(error, reason, t_stop):
    assert isinstance(error, DivergenceError)
    assert (error.reason, error.signal) == (reason, "u_a")
    assert error.time == pytest.approx(t_stop, abs=1e-6)


@pytest.mark.parametrize("reason", CASES)
def test_simulate_stops_at_the_known_time(reason):
    scenario, options, t_stop = CASES[reason]
    response = twr.simulate(scenario, guards=mc.Guards(on_divergence="flag"),
                            **options)
    check_stop(response.divergence, reason, t_stop)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("reason", CASES)
def test_batch_stops_where_simulate_does(reason, engine):
    scenario, options, t_stop = CASES[reason]
    free = scenario.replace(u_b=1.0)          # never near a bound
    batch = simulate_batch([free, scenario], guards=FLAG,
                           engine=engine, **options)
    assert list(batch.diverged) == [False, True]
    assert batch.t_stop[1] == pytest.approx(t_stop, abs=1e-6)
    check_stop(batch.divergence(1), reason, t_stop)
    run = batch.response(1)
    check_stop(run.divergence, reason, t_stop)
    assert run.time[-1] <= t_stop + 1e-6 and run.time[-1] > t_stop - 0.011
    with pytest.raises(DivergenceError) as info:
        simulate_batch(scenario, engine=engine, **options)
    check_stop(info.value, reason, t_stop)


@pytest.mark.parametrize("engine", ["generated", "python"])
@pytest.mark.parametrize("reason", CASES)
def test_fused_stops_where_simulate_does(reason, engine):
    scenario, options, t_stop = CASES[reason]
    response = simulate_fused(scenario, guards=FLAG, engine=engine,
                              **options)
    check_stop(response.divergence, reason, t_stop)


def test_a_run_started_at_its_bound_is_refused_as_by_simulate():
    at_bound = RAMP.replace(u_b=6.0)
    with pytest.raises(ValueError, match="^velocity_bound: the initial "
                                         "command u_a = 6 already"):
        twr.simulate(at_bound, velocity_bound=5.0)
    with pytest.raises(ValueError, match=r"^velocity_bound: scenarios\[1\]: "
                                         "the initial command u_a = 6"):
        simulate_batch([RAMP, at_bound], velocity_bound=5.0, engine="generated")
    with pytest.raises(ValueError, match="^velocity_bound: the initial"):
        simulate_fused(at_bound, velocity_bound=5.0, engine="generated")


def test_no_bound_lets_the_run_go_on():
    scenario, options, _ = CASES["bound"]
    batch = simulate_batch(scenario, engine="generated", velocity_bound=None)
    assert not batch.diverged[0]
    with pytest.raises(ValueError, match="^windup_factor: must be > 1"):
        simulate_batch(scenario, engine="generated", windup_factor=0.5)


@pytest.mark.parametrize("engine", ENGINES)
def test_guards_bounds_stop_a_batch_run_as_a_velocity_bound(engine):
    # |u_a| = 0.1 + 2 t reaches 5 at t = 2.45, whoever sets the bound
    t_stop = (5.0 - 0.1) / 2
    guards = mc.Guards(bounds={"u_a": 5.0}, on_divergence="flag")
    batch = simulate_batch(RAMP, engine=engine, guards=guards)
    check_stop(batch.divergence(0), "bound", t_stop)
    fused = simulate_fused(RAMP, guards=guards, engine="generated")
    check_stop(fused.divergence, "bound", t_stop)
