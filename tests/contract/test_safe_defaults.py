"""The safe defaults and the argument helpers of issue 12, by hand.

The bounds are checked against their formulas with numbers worked out
by hand; the step budget against a count of solver steps of an ODE whose
steps are known (RK45 with a fixed largest step).
"""

import control as ct
import numpy as np
import pytest
from scipy.integrate import RK23

from mrac_control import adaptive_law, twr
from mrac_control._validation import (as_budget, as_solver_method,
                                      check_keywords, check_system_keywords,
                                      refuse_timebase)
from mrac_control.sim.guards import (DEFAULT_GAIN_BOUND_FACTOR,
                                     DEFAULT_MAX_STEPS, default_gain_bound,
                                     guarded_response)
from mrac_control.twr.guards import velocity_bounds


def test_default_gain_bound_formula():
    assert DEFAULT_GAIN_BOUND_FACTOR == 100.0
    assert default_gain_bound(np.eye(2, 3)) == 100.0      # the paper's
    assert default_gain_bound([[0.0, -3.0]]) == 300.0
    assert default_gain_bound(np.zeros(4)) == 100.0       # the floor
    assert default_gain_bound([2.0], factor=10, floor=5) == 50.0
    assert default_gain_bound([]) == 100.0


def test_velocity_bounds_formula():
    # R = 0.1, b = 0.4, limit 20 rad/s: the wheels deliver at most
    # u = R w = 2 m/s and r = 2 R w / b = 10 rad/s
    robot = twr.RobotOptions(0.1, 0.4, max_wheel_speed=20.0).check()
    bounds = velocity_bounds(robot)
    assert bounds == pytest.approx({"u_a": 20.0, "r_a": 100.0})
    assert velocity_bounds(robot, windup_factor=2.0) == pytest.approx(
        {"u_a": 4.0, "r_a": 20.0})
    # a start that commands more than the wheels deliver raises the bound
    assert velocity_bounds(robot, initial={"u_a": -5.0, "r_a": 1.0}) == \
        pytest.approx({"u_a": 50.0, "r_a": 100.0})
    with pytest.raises(ValueError, match="^windup_factor: must be > 1"):
        velocity_bounds(robot, windup_factor=0.5)
    assert velocity_bounds(None) == {"u_a": 1e3, "r_a": 1e3}
    assert velocity_bounds(None, velocity_bound=None) == {}
    assert velocity_bounds(robot, None, None) == {}


def test_step_budget_counts_accepted_steps():
    # x' = 1 with max_step 0.01; the accepted step times are counted by
    # a hand-written event (solve_ivp calls events once per accepted
    # step, and once at t0)
    sys = ct.nlsys(lambda t, x, u, p: np.ones(1), None, inputs=0, states=1,
                   outputs=1, name="ramp")
    t = np.linspace(0.0, 1.0, 11)
    times = []

    def count(t, x):
        times.append(t)
        return 1.0

    free = guarded_response(sys, t, 0.0, 0.0, max_steps=None,
                            on_divergence="flag", solve_ivp_kwargs={
                                "max_step": 0.01, "events": [count]})
    steps = len(times) - 1
    assert not free.diverged and steps > 90
    kw = {"solve_ivp_kwargs": {"max_step": 0.01}, "on_divergence": "flag"}
    assert not guarded_response(sys, t, 0.0, 0.0, max_steps=steps,
                                **kw).diverged
    short = guarded_response(sys, t, 0.0, 0.0, max_steps=40, **kw)
    assert short.divergence.reason == "steps"
    # the budget runs out on the 41st accepted step
    assert short.divergence.time == pytest.approx(times[41], abs=1e-12)
    assert short.divergence.signal == "x[0]"
    assert short.time[-1] <= short.divergence.time
    assert DEFAULT_MAX_STEPS == 10_000


def test_keyword_helpers():
    with pytest.raises(TypeError, match=r"^gama: unknown keyword of "
                                        r"adaptive_law; did you mean "
                                        r"gamma_x, (gamma_w, )?gamma_r"):
        check_system_keywords({"gama": 2.0}, adaptive_law)
    with pytest.raises(TypeError, match=r"^zzz: unknown keyword of f; known "
                                        r"keywords are a, b"):
        check_keywords({"zzz": 1}, ["b", "a"], "f")
    assert check_system_keywords({"name": "x", "dt": 0}, adaptive_law)
    with pytest.raises(ValueError, match=r"^dt: adaptive_law is a "
                                         r"continuous-time"):
        check_system_keywords({"dt": 0.1}, adaptive_law)
    assert check_system_keywords({"dt": 0.1}, adaptive_law, refuse_dt=False)
    assert refuse_timebase({"dt": None}, "f") == {"dt": None}
    with pytest.raises(ValueError, match="^dt:"):
        refuse_timebase({"dt": True}, "f")


def test_solver_method_and_budget_helpers():
    assert as_solver_method("LSODA") == "LSODA"
    assert as_solver_method(RK23) is RK23
    with pytest.raises(ValueError, match=r"^method: unknown .*did you mean "
                                         r"RK45"):
        as_solver_method("RK46")
    with pytest.raises(TypeError, match="^method:"):
        as_solver_method(dict)
    assert as_budget("auto", "b", 7) == 7
    assert as_budget(None, "b", 7) is None
    assert as_budget(3, "b", 7, integer=True) == 3
    with pytest.raises(ValueError, match="^b:"):
        as_budget("many", "b", 7)
    with pytest.raises(TypeError, match="^b:"):
        as_budget(2.5, "b", 7, integer=True)


def test_dataclasses_check_at_creation_and_check_still_normalises():
    opts = twr.RobotOptions(time_constant=0.2, slip=[0.9, 0.8])
    assert opts.slip == [0.9, 0.8]                 # kept as given
    assert opts.check().slip == (0.9, 0.8)         # normalised copy
    assert opts.check().time_constant == (0.2, 0.2)
    scenario = twr.Scenario(Am=[[-1, 0, 0], [0, -2, 0], [0, 0, -3]])
    assert isinstance(scenario.check().Am, np.ndarray)
    scenario.horizon = -1.0             # assignment is checked by check()
    with pytest.raises(ValueError, match="^horizon:"):
        scenario.check()
