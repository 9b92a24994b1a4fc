"""One contract at the door: every path parses its arguments alike.

Each bad time vector, input or initial state gets the same message,
naming the caller's own argument, through `mc.simulate` on each engine,
`guarded_response`, the generated engines' `input_output_response`, the
sampled mode and the concurrent-learning mode; and every path
interpolates the inputs linearly between the time points, held at the
ends (values computed by hand).
"""

import re

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control.engine.response import input_output_response
from mrac_control.sim.guards import guarded_response
from mrac_control.sim.history import concurrent_response
from mrac_control.sim.inputs import (as_initial_state, as_inputs, as_timepts,
                                     input_function, inputs_at)

T = np.linspace(0.0, 1.0, 11)


def _integrator(name, signal):
    """x' = signal, y = x, its signals named after `name`."""
    return ct.ss(0.0, 1.0, 1.0, 0.0, inputs=signal, outputs=f"y{name}",
                 states=f"x{name}", name=name)


def _integrators():
    """Two integrators x' = u, y = x, side by side (2 states, 1 input)."""
    return ct.interconnect([_integrator("a", "u"), _integrator("b", "u")],
                           inputs="u", outputs=["ya", "yb"], name="pair")


LOOP = _integrators()

#: bad argument -> (keyword arguments, exception, message start)
BAD = {
    "nan scalar input": (dict(inputs=np.nan), ValueError,
                         "inputs: has non-finite entries (NaN or inf)"),
    "nan in inputs": (dict(inputs=np.r_[np.ones(10), np.nan]), ValueError,
                      "inputs: has non-finite entries (NaN or inf)"),
    "inf in inputs": (dict(inputs=np.r_[np.inf, np.ones(10)]), ValueError,
                      "inputs: has non-finite entries (NaN or inf)"),
    "inputs of the wrong shape": (
        dict(inputs=np.ones(7)), ValueError,
        "inputs: expected a scalar or shape (1, 11) (inputs x time points), "
        "got shape (7,)"),
    "inputs not numbers": (dict(inputs="fast"), TypeError,
                           "inputs: expected a numeric"),
    "decreasing time points": (
        dict(timepts=T[::-1]), ValueError,
        "timepts: must be at least two strictly increasing time points"),
    "repeated time point": (
        dict(timepts=np.r_[0.0, T]), ValueError,
        "timepts: must be at least two strictly increasing time points"),
    "one time point": (
        dict(timepts=[0.0]), ValueError,
        "timepts: must be at least two strictly increasing time points"),
    "nan time point": (dict(timepts=np.r_[T[:-1], np.nan]), ValueError,
                       "timepts: has non-finite entries (NaN or inf)"),
    "unknown block in the dict": (
        dict(initial_state={"c": [1.0]}), ValueError,
        "initial_state: no subsystem with states named ['c']; subsystems "
        "are ['a', 'b']"),
    "dict entry of the wrong size": (
        dict(initial_state={"a": [1.0, 2.0]}), ValueError,
        "initial_state['a']: expected 1 entries, got 2"),
    "X0 of the wrong length": (dict(initial_state=[1.0, 2.0, 3.0]),
                               ValueError,
                               "initial_state: expected 2 entries, got 3"),
    "non-finite X0": (dict(initial_state=[0.0, np.nan]), ValueError,
                      "initial_state: b_xb is not finite"),
}


def _call(door, kwargs):
    args = dict(timepts=T, inputs=0.0, initial_state=0.0)
    args.update(kwargs)
    if door in ("python", "generated", "compiled"):
        return mc.simulate(LOOP, args.pop("timepts"), engine=door, **args)
    if door == "guarded_response":
        return guarded_response(LOOP, **args)
    return input_output_response(LOOP, engine="generated", **args)


DOORS = ["python", "generated", "compiled", "guarded_response",
         "input_output_response"]


@pytest.mark.parametrize("door", DOORS)
@pytest.mark.parametrize("case", list(BAD))
def test_each_bad_input_gets_one_message_on_every_door(case, door):
    if door == "compiled":
        pytest.importorskip("numba")
    kwargs, error, message = BAD[case]
    with pytest.raises(error, match="^" + re.escape(message)):
        _call(door, kwargs)


def test_nan_input_is_not_an_algebraic_loop():
    with pytest.raises(ValueError, match="^inputs: has non-finite"):
        mc.simulate(LOOP, T, np.nan)


def test_the_parsers_name_the_argument_they_are_given():
    with pytest.raises(ValueError, match=r"^horizon: must be at least two"):
        as_timepts([1.0, 1.0], "horizon")
    with pytest.raises(ValueError, match=r"^reference: has non-finite"):
        as_inputs([np.inf], 1, [0.0], "reference")
    with pytest.raises(ValueError, match=r"^x0\['b'\]: expected 1 entries"):
        as_initial_state({"b": [1.0, 2.0]}, LOOP, "x0")
    with pytest.raises(TypeError, match=r"^x0: a dict of block names needs"):
        as_initial_state({"a": 1.0}, LOOP.syslist[0], "x0")


def test_initial_state_parses_scalars_dicts_and_columns():
    assert as_initial_state(1.5, LOOP).tolist() == [1.5, 1.5]
    assert as_initial_state([[1.0], [2.0]], LOOP).tolist() == [1.0, 2.0]
    assert as_initial_state({"b": 3.0}, LOOP).tolist() == [0.0, 3.0]
    assert as_initial_state(None, LOOP).tolist() == [0.0, 0.0]


def test_constant_vector_only_where_asked():
    table = as_inputs([1.0, 2.0], 2, [0.0, 1.0, 2.0], vector=True)
    assert table.tolist() == [[1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]
    with pytest.raises(ValueError, match=r"^inputs: expected a scalar or "
                       r"shape \(2, 3\)"):
        as_inputs([1.0, 2.0], 2, [0.0, 1.0, 2.0])


#: u through (0, 0), (1, 2), (3, 1): by hand, u(0.5) = 1, u(2) = 1.5.
TIMES = np.array([0.0, 1.0, 3.0])
ROW = np.array([0.0, 2.0, 1.0])
AT = {0.0: 0.0, 0.5: 1.0, 1.0: 2.0, 2.0: 1.5, 2.5: 1.25, 3.0: 1.0}


def test_both_forms_of_the_interpolator_agree_with_the_hand_values():
    u = input_function(TIMES, ROW[None])
    table = np.vstack([ROW, 2 * ROW])
    out = np.zeros(2)
    for t, value in AT.items():
        assert u(t)[0] == pytest.approx(value, abs=1e-15)
        inputs_at(t, TIMES, table, out)
        assert out == pytest.approx([value, 2 * value], abs=1e-15)
    np.testing.assert_allclose(u(np.array(list(AT)))[0], list(AT.values()),
                               atol=1e-15)
    # outside the time points the Python form holds the end values (the
    # solvers never ask there; the compiled form extrapolates)
    assert u(-1.0)[0] == 0.0 and u(4.0)[0] == 1.0


def _cascade():
    """xa' = u, xb' = xa: xb is the double integral of u."""
    return ct.interconnect([_integrator("a", "u"), _integrator("b", "ya")],
                           inputs="u", outputs=["ya", "yb"], name="cascade")


@pytest.mark.parametrize("engine", ["python", "generated"])
def test_the_integrals_of_the_input_on_each_engine(engine):
    # on [0, 1] u = 2t: xa = t^2, xb = t^3 / 3; on [1, 3], s = t - 1,
    # u = 2 - s / 2: xa = 1 + 2 s - s^2 / 4, xb = 1/3 + s + s^2 - s^3 / 12
    t = np.array([0.0, 1.0, 2.0, 3.0])
    u = np.array([0.0, 2.0, 1.5, 1.0])
    resp = mc.simulate(_cascade(), t, u, [0.0, 0.0], engine=engine,
                       rtol=1e-10, atol=1e-12, max_step=0.25)
    np.testing.assert_allclose(resp.states[0], [0.0, 1.0, 2.75, 4.0],
                               atol=1e-8)
    np.testing.assert_allclose(resp.states[1], [0.0, 1 / 3, 2.25, 17 / 3],
                               atol=1e-8)
    np.testing.assert_allclose(np.ravel(resp.inputs), u)


def test_the_sampled_mode_reads_the_interpolated_input_at_the_samples():
    # the controller passes r on every 0.25 s, the plant integrates it:
    # r at 0, .25, .5, .75 is 0, .5, 1, 2 (u through (0,0), (.5,1), (1,3))
    plant = ct.ss(0.0, 1.0, 1.0, 0.0, inputs="u", outputs="y", states="x",
                  name="p")
    gain = ct.ss([], [], [], 1.0, inputs="r", outputs="u", dt=0.25,
                 name="c")
    loop = mc.sampled_system(plant, gain)
    resp = mc.simulate(loop, [0.0, 0.5, 1.0], [0.0, 1.0, 3.0], [0.0],
                       rtol=1e-10, atol=1e-12)
    assert resp.states[0, -1] == pytest.approx(0.25 * (0 + 0.5 + 1 + 2),
                                               abs=1e-9)
    with pytest.raises(ValueError, match="^inputs: has non-finite"):
        mc.simulate(loop, [0.0, 0.5, 1.0], [0.0, np.nan, 3.0], [0.0])
    with pytest.raises(ValueError, match=r"^timepts: must be at least two"):
        mc.simulate(loop, [0.0, 0.5, 0.5], 0.0, [0.0])
    with pytest.raises(ValueError, match=r"^initial_state: expected 1 "
                       r"entries, got 2"):
        mc.simulate(loop, [0.0, 0.5, 1.0], 0.0, [0.0, 1.0])


def test_the_concurrent_mode_parses_at_the_same_door():
    from mrac_control.examples.wing_rock import WING_ROCK_A, wing_rock_loop

    loop, x0, law = wing_rock_loop(True, concurrent_learning=(
        mc.concurrent_learning(4, sample_time=0.5, A=WING_ROCK_A)))
    for kwargs, message in [
            (dict(inputs=np.nan), "inputs: has non-finite entries"),
            (dict(timepts=T[::-1]), "timepts: must be at least two"),
            (dict(initial_state=np.zeros(3)),
             f"initial_state: expected {loop.nstates} entries, got 3")]:
        args = dict(timepts=T, inputs=0.0, initial_state=x0)
        args.update(kwargs)
        with pytest.raises(ValueError, match="^" + re.escape(message)):
            mc.simulate(loop, **args)
        with pytest.raises(ValueError, match="^" + re.escape(message)):
            concurrent_response(loop, args.pop("timepts"), law=law.name,
                                **args)
