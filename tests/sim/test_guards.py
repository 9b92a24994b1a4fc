"""The divergence guard's pieces, on hand-made cases.

Boundaries named in the docstrings (a value exactly on its bound, equal
time points, a budget of exactly N steps), NaN through every bound, the
documented defaults, and each helper against its formula.
"""

import copy
import pickle

import control as ct
import numpy as np
import pytest

from mrac_control.sim._watch import (STATUS_REASONS, DivergenceError, Watch,
                                     fastest_state, stop_error)
from mrac_control.sim.guards import (ON_DIVERGENCE, checked_bounds,
                                     gain_bound_value, guarded_response,
                                     start_outside_error)
from mrac_control.sim.inputs import as_initial_state, as_inputs, input_function


def _input_at(timepts, inputs, ninputs):
    return input_function(timepts, as_inputs(inputs, ninputs, timepts))


def _initial_vector(initial_state, sys, labels):
    return as_initial_state(initial_state, sys)


def line(rate=1.0):
    """x' = rate, y = x (x(t) = x0 + rate t)."""
    return ct.nlsys(lambda t, x, u, p: np.full(1, rate), lambda t, x, u, p: x,
                    inputs=0, states=["x"], outputs=["y"], name="line")


def _watch(limits=(2.0,), oidx=(), max_steps=None, max_wall_time=None,
           sys=None):
    sys = sys or line()
    sidx = np.array([0] if len(limits) > len(oidx) else [], dtype=int)
    return Watch(sys, ["x"], ["x"] * len(limits), sidx,
                 np.array(oidx, dtype=int), np.array(limits, dtype=float),
                 lambda t: np.zeros(0), None, 0.0, np.zeros(1), max_steps,
                 max_wall_time)


def test_fastest_state_is_the_largest_relative_rate():
    # |dx| / (1 + |x|): 2/2 = 1, 3/4 = 0.75, 0.5/1 = 0.5
    assert fastest_state([1.0, 3.0, 0.0], [2.0, -3.0, 0.5]) == 0
    assert fastest_state([1.0, 0.0, 0.0], [2.0, -3.0, 0.5]) == 1
    # a non-finite derivative counts as infinitely fast
    assert fastest_state([0.0, 1e9], [1e9, np.nan]) == 1
    assert fastest_state([0.0, 1e9], [1e9, -np.inf]) == 1


def test_stop_error_words_each_reason():
    e = stop_error("bound", time=1.5, signal="K", value=7.0, bound=6.0)
    assert str(e) == "simulation diverged at t = 1.5: K = 7 reached its bound 6"
    assert (e.time, e.signal, e.value, e.bound, e.reason) == (1.5, "K", 7.0,
                                                             6.0, "bound")
    e = stop_error("bound", time=1, signal="K", value=np.nan, bound=6.0,
                   prefix="run 3")
    assert str(e) == "run 3 diverged at t = 1: K reached its bound 6"
    assert str(stop_error("nonfinite", time=2, signal="x")) == \
        "simulation diverged at t = 2: x is not finite"
    e = stop_error("solver", time=2, signal="x", value=3.0, detail="failed",
                   cause="is the largest state")
    assert str(e) == ("simulation diverged at t = 2: the solver stopped "
                      "(failed); x = 3 is the largest state")
    e = stop_error("steps", time=4, signal="x", budget="10 solver steps",
                   rate=2.5, detail="mean step 0.1")
    assert str(e).startswith("simulation stopped at t = 4: its budget of 10 "
                             "solver steps ran out (mean step 0.1); the loop "
                             "is stiff, x changes fastest (d/dt = 2.5). Lower")
    with pytest.raises(ValueError, match="^reason: unknown"):
        stop_error("windy", time=0, signal="x")
    assert STATUS_REASONS == {1: "solver", 2: "bound", 3: "steps",
                              4: "nonfinite"}
    assert ON_DIVERGENCE == ("raise", "flag")


def test_divergence_error_survives_copy_and_pickle():
    e = DivergenceError("m", time=1.0, signal="K", value=3.0, bound=2.0,
                        reason="bound")
    for clone in (copy.copy(e), copy.deepcopy(e), pickle.loads(pickle.dumps(e))):
        assert type(clone) is DivergenceError and str(clone) == "m"
        assert (clone.time, clone.signal, clone.value, clone.bound,
                clone.reason) == (1.0, "K", 3.0, 2.0, "bound")
    assert np.isnan(DivergenceError("m", time=0, signal="x").value)
    assert DivergenceError("m", time=0, signal="x").reason == "bound"


def test_watch_margin_on_inside_and_exactly_on_the_bound():
    w = _watch(limits=(0.8,))
    assert w(0.1, np.array([0.5])) == pytest.approx(0.3)
    assert w(0.2, np.array([-0.6])) == pytest.approx(0.2)
    assert w(0.25, np.array([-9.0])) < 0 and w.found["value"] == -9.0
    w = _watch(limits=(2.0,))
    assert w(0.1, np.array([0.5])) == 1.0          # the budget's 1 caps it
    assert not w.found
    assert w(0.3, np.array([2.0])) == 0.0          # on the bound: reached
    assert w.found == {"t": 0.3, "signal": "x", "value": 2.0, "bound": 2.0,
                       "reason": "bound"}
    # an earlier crossing replaces a later one, a later one does not
    w.record(0.25, "x", -2.0, 2.0, "bound")
    w.record(0.4, "x", 9.0, 2.0, "bound")
    assert w.found["t"] == 0.25 and w.found["value"] == -2.0


def test_watch_nan_through_the_bound_and_nonfinite_states():
    nan_output = ct.nlsys(lambda t, x, u, p: x, lambda t, x, u, p: x * np.nan,
                          inputs=0, states=["x"], outputs=["y"])
    w = _watch(limits=(5.0,), oidx=(0,), sys=nan_output)
    assert w(0.1, np.array([1.0])) == -1.0         # NaN margin: crossed
    assert w.found["reason"] == "bound" and np.isnan(w.found["value"])
    w = _watch()
    assert w(0.1, np.array([np.inf])) == -1.0
    assert w.found["reason"] == "nonfinite" and w.found["signal"] == "x"
    assert w.steps == 0                            # not an accepted step


def test_watch_step_budget_counts_strictly_later_times():
    w = _watch(limits=(), max_steps=2)
    w.limits = np.zeros(0)
    assert w(0.1, np.zeros(1)) == 1.0 and w.steps == 1
    assert w(0.1, np.zeros(1)) == 1.0 and w.steps == 1   # equal time
    assert w(0.2, np.zeros(1)) == 1.0 and w.steps == 2   # budget: 2 is fine
    assert w(0.3, np.zeros(1)) == 0.0 and w.steps == 3   # the third: stop
    assert w.stop_at == 0.3 and w.found["reason"] == "steps"
    assert w(0.35, np.zeros(1)) == pytest.approx(-0.05)  # t_b - t
    assert w.last_t == 0.35


def test_gain_bound_value_cases():
    gains = np.array([0.5, -3.0])
    assert gain_bound_value("auto", gains) == 300.0
    assert gain_bound_value("auto", np.zeros(0)) is None
    assert gain_bound_value(None, gains) is None
    assert gain_bound_value(7, gains) == 7.0
    with pytest.raises(ValueError, match="^gain_bound: expected 'auto'"):
        gain_bound_value("Auto", gains)
    with pytest.raises(ValueError, match="^gain_bound: the system has no"):
        gain_bound_value(7.0, np.zeros(0))
    with pytest.raises(ValueError, match="^gain_bound: must be > 0"):
        gain_bound_value(0.0, gains)
    with pytest.raises(ValueError, match="^gain_bound: must be finite"):
        gain_bound_value(np.nan, gains)


def test_checked_bounds_cases():
    assert checked_bounds(None, ["x"], ["y"]) == {}
    assert checked_bounds({"x": 2, "y": 3.5}, ["x"], ["y"]) == {"x": 2.0,
                                                                "y": 3.5}
    with pytest.raises(TypeError, match="^bounds: expected a dict"):
        checked_bounds([("x", 1.0)], ["x"], ["y"])
    with pytest.raises(ValueError, match="^bounds: no state or output named 'z'"):
        checked_bounds({"z": 1.0}, ["x"], ["y"])
    with pytest.raises(ValueError, match=r"^bounds\['x'\]: must be finite"):
        checked_bounds({"x": np.nan}, ["x"], ["y"])
    with pytest.raises(ValueError, match=r"^bounds\['x'\]: must be > 0"):
        checked_bounds({"x": 0.0}, ["x"], ["y"])


def test_start_outside_error_names_its_source():
    e = start_outside_error("x", 3.0, 2.0, {"x": 2.0})
    assert str(e) == ("bounds['x']: initial_state has x = 3, already outside "
                      "the bound 2")
    e = start_outside_error("K[0]", 300.0, 100.0, None)
    assert str(e).startswith("gain_bound: initial_state has K[0] = 300")


def test_input_at_interpolates_like_input_output_response():
    t = np.array([0.0, 1.0, 3.0])
    assert list(_input_at(t, 2.5, 2)(0.7)) == [2.5, 2.5]
    one = _input_at(t, np.array([0.0, 2.0, 6.0]), 1)
    assert one(0.5) == pytest.approx([1.0]) and one(2.0) == pytest.approx([4.0])
    two = _input_at(t, np.array([[0.0, 2.0, 6.0], [1.0, 1.0, -1.0]]), 2)
    np.testing.assert_allclose(two(2.0), [4.0, 0.0])
    with pytest.raises(ValueError, match=r"^inputs: expected a scalar or "
                       r"shape \(2, 3\).*got shape \(3,\)"):
        _input_at(t, np.zeros(3), 2)
    with pytest.raises(TypeError, match="^inputs: expected a numeric"):
        _input_at(t, "fast", 1)


def test_initial_vector_cases():
    sys = ct.nlsys(lambda t, x, u, p: x, None, inputs=0, states=["a", "b"],
                   outputs=2)
    assert list(_initial_vector(1.5, sys, ["a", "b"])) == [1.5, 1.5]
    assert list(_initial_vector([[1.0], [2.0]], sys, ["a", "b"])) == [1.0, 2.0]
    with pytest.raises(ValueError, match="^initial_state: expected 2 entries, got 3"):
        _initial_vector([1.0, 2.0, 3.0], sys, ["a", "b"])
    with pytest.raises(ValueError, match="^initial_state: b is not finite"):
        _initial_vector([1.0, np.nan], sys, ["a", "b"])


def test_guarded_response_boundaries():
    sys = line()
    t = np.linspace(0.0, 1.0, 11)
    # a start exactly on the bound is outside it
    with pytest.raises(ValueError, match=r"^bounds\['x'\]: initial_state has "
                       r"x = 2, already outside"):
        guarded_response(sys, t, 0.0, 2.0, bounds={"x": 2.0})
    guarded_response(sys, t, 0.0, 1.0, bounds={"x": 2.5})   # reaches 2.0
    with pytest.raises(ValueError, match="^timepts: must be at least two"):
        guarded_response(sys, [0.0, 0.5, 0.5, 1.0])
    with pytest.raises(ValueError, match="^timepts: must be at least two"):
        guarded_response(sys, [0.0])
    with pytest.raises(ValueError, match="^on_divergence: must be one of"):
        guarded_response(sys, t, on_divergence="warn")
    with pytest.raises(TypeError, match="^sys: expected"):
        guarded_response("line", t)
    with pytest.raises(TypeError, match="^ignore_errors: not accepted"):
        guarded_response(sys, t, ignore_errors=True)


def test_flagged_crossing_of_a_line_at_its_closed_form_time():
    # x = 0.5 + 2 t reaches 1.7 at t = 0.6
    resp = guarded_response(line(2.0), np.linspace(0, 1, 101), 0.0, 0.5,
                            bounds={"y": 1.7}, on_divergence="flag",
                            solve_ivp_kwargs={"events": lambda t, x: 1.0})
    assert resp.diverged and resp.divergence.signal == "y"
    assert resp.divergence.time == pytest.approx(0.6, abs=1e-9)
    assert resp.divergence.bound == 1.7
    assert resp.time[-1] <= 0.6 + 1e-9


def test_a_nan_at_a_bound_is_reported_as_not_finite_when_it_appears():
    # x = 1 - t, y = sqrt(x): finite (and far inside its bound 10) until
    # t = 1, NaN after; the report says the output is not finite, at the
    # time it turned NaN, with no value shown (the bound kept)
    root = ct.nlsys(lambda t, x, u, p: np.full(1, -1.0),
                    lambda t, x, u, p: np.sqrt(x), inputs=0, states=["x"],
                    outputs=["y"], name="root")
    with np.errstate(invalid="ignore"):
        resp = guarded_response(root, np.linspace(0.0, 2.0, 21), 0.0, 1.0,
                                bounds={"y": 10.0}, on_divergence="flag")
    error = resp.divergence
    assert (error.reason, error.signal, error.bound) == ("nonfinite", "y",
                                                         10.0)
    assert np.isnan(error.value)
    assert error.time == pytest.approx(1.0, abs=1e-6)
    assert str(error).startswith(f"simulation diverged at t = "
                                 f"{error.time:.6g}: y is not finite")
    assert resp.time[-1] <= 1.0 + 1e-6


def test_a_state_bound_reports_the_crossing_value_and_bound():
    # x = 0.5 + 2 t reaches its bound 1.7 at t = 0.6: value and bound 1.7
    resp = guarded_response(line(2.0), np.linspace(0, 1, 11), 0.0, 0.5,
                            bounds={"x": 1.7}, on_divergence="flag")
    error = resp.divergence
    assert (error.reason, error.signal, error.bound) == ("bound", "x", 1.7)
    assert error.time == pytest.approx(0.6, abs=1e-9)
    assert error.value == pytest.approx(1.7, abs=1e-8)
    assert "x = 1.7 reached its bound 1.7" in str(error)


def test_documented_defaults_of_the_guard():
    from mrac_control.sim import guards
    assert guards.DEFAULT_MAX_STEPS == 10_000
    assert guards.DEFAULT_GAIN_BOUND_FACTOR == 100.0
    assert guards.DEFAULT_GAIN_BOUND_FLOOR == 1.0
    assert guards.DEFAULT_MAX_WALL_TIME is None


def test_step_budget_stops_a_run_and_names_the_fastest_state():
    two = ct.nlsys(lambda t, x, u, p: np.array([0.1, 5.0]), None, inputs=0,
                   states=["slow", "fast"], outputs=2, name="two")
    resp = guarded_response(two, np.linspace(0, 1, 11), 0.0, [0.0, 0.0],
                            max_steps=3, on_divergence="flag",
                            solve_ivp_kwargs={"max_step": 0.01,
                                              "first_step": 0.01})
    err = resp.divergence
    assert err.reason == "steps" and err.signal == "fast"
    # the fourth accepted step (t = 0.04 with max_step 0.01) spends it
    assert err.time == pytest.approx(0.04, abs=1e-9)
    assert "budget of 3 solver steps ran out" in str(err)
    assert "(d/dt = 5)" in str(err)


def test_documented_defaults_of_the_robot_guard():
    from mrac_control.twr import guards as twr_guards
    assert twr_guards.DEFAULT_WINDUP_FACTOR == 10.0
    assert twr_guards.DEFAULT_VELOCITY_BOUND == 1e3
