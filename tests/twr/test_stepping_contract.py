"""The contract of twr.TrackingController: times, inputs, state files.

Issue 21: `step` ignored its `t` (nan, times going back and calls 1 s
apart at Ts = 0.02 were all accepted), a posture of the wrong length
gave numpy's broadcast error, and a state file with gains written as
"1" or true loaded them as 1.0, a deeply nested one raised a raw
RecursionError.
"""

import json
import math
import re

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.stepping import STATE_FORMAT, TIME_TOLERANCE

TS = 0.02
# The paper's start: A at (0.2, 3) heading 90 deg, B at (0, 2) heading 0
# with u_b = 2, r_b = 0.5.
POSTURE = (0.2, 3.0, math.pi / 2)
REFERENCE = (0.0, 2.0, 0.0, 2.0, 0.5)


def first_commands():
    """The first sample's commands, by hand.

    Posture error (eq. 13) at psi_a = pi/2: x_e = (y_b - y_a) = -1,
    y_e = -(x_b - x_a) = 0.2. The initial K1 = eye(2, 3), r = 0:
    u = -K1 x = (1, -0.2), so u_a = u_b - u_1 = 1 and
    r_a = r_b - u_2 = 0.7.
    """
    return 1.0, 0.7


def controller():
    return twr.TrackingController(twr.paper_scenario(), TS)


def snapshot(ctrl):
    return ({name: z.copy() for name, z in ctrl.state.items()},
            ctrl.samples, ctrl.last_time)


def assert_unchanged(ctrl, before):
    state, samples, last_time = before
    assert ctrl.samples == samples and ctrl.last_time == last_time
    assert set(ctrl.state) == set(state)
    for name, value in state.items():
        np.testing.assert_array_equal(ctrl.state[name], value)


def test_the_first_step_gives_the_hand_computed_commands():
    np.testing.assert_allclose(controller().step(0.0, POSTURE, REFERENCE),
                               first_commands(), rtol=0, atol=1e-12)


@pytest.mark.parametrize("t", [-7.5, 0.0, 1234.56])
def test_the_first_call_may_be_at_any_finite_time(t):
    ctrl = controller()
    ctrl.step(t, POSTURE, REFERENCE)
    assert ctrl.last_time == t
    ctrl.step(t + TS, POSTURE, REFERENCE)
    assert ctrl.samples == 2


@pytest.mark.parametrize("t, error, pattern", [
    (float("nan"), ValueError, r"^t: must be finite, got nan"),
    (float("inf"), ValueError, r"^t: must be finite, got inf"),
    ("0.02", TypeError, r"^t: expected a real number, got str"),
    (True, TypeError, r"^t: expected a real number, got bool"),
    (None, TypeError, r"^t: expected a real number, got NoneType"),
])
def test_a_time_that_is_not_a_finite_number_is_refused(t, error, pattern):
    ctrl = controller()
    with pytest.raises(error, match=pattern):
        ctrl.step(t, POSTURE, REFERENCE)
    ctrl.step(0.0, POSTURE, REFERENCE)
    before = snapshot(ctrl)
    with pytest.raises(error, match=pattern):
        ctrl.step(t, POSTURE, REFERENCE)
    assert_unchanged(ctrl, before)


# previous sample at 0.1, so the next is expected at 0.1 + 0.02 = 0.12
@pytest.mark.parametrize("t, what", [
    (0.1, r"repeats the previous sample's time"),
    (0.08, r"goes back from the previous sample"),
    (-3.0, r"goes back from the previous sample"),
    (0.13, r"is 1\.5 sample times after the previous one"),
    # calls 1 s apart at Ts = 0.02: (1.1 - 0.1) / 0.02 = 50 sample times
    (1.1, r"leaves a gap of 50 sample times \(49 samples missed\)"),
    (0.16, r"leaves a gap of 3 sample times \(2 samples missed\)"),
])
def test_a_time_off_the_next_sample_is_refused(t, what):
    ctrl = controller()
    ctrl.step(0.1, POSTURE, REFERENCE)
    before = snapshot(ctrl)
    expected = 0.1 + 0.02
    with pytest.raises(ValueError) as info:
        ctrl.step(t, POSTURE, REFERENCE)
    message = str(info.value)
    assert message.startswith(f"t: expected the next sample at {expected!r}")
    assert f"got {t!r}" in message
    assert "previous one, 0.1, plus sample_time = 0.02" in message
    assert re.search(what, message)
    assert_unchanged(ctrl, before)
    # the refused call changed nothing: the next sample is still 0.12
    ctrl.step(expected, POSTURE, REFERENCE)
    assert ctrl.samples == 2


def test_the_time_tolerance_is_one_millionth_of_a_sample():
    # tolerance 1e-6 * 0.02 = 2e-8 s (plus 4 ulp of t, 1.4e-17 here)
    assert TIME_TOLERANCE == 1e-6
    ctrl = controller()
    ctrl.step(0.0, POSTURE, REFERENCE)
    ctrl.step(0.02 + 1.5e-8, POSTURE, REFERENCE)       # inside: accepted
    with pytest.raises(ValueError, match=r"^t: expected the next sample"):
        ctrl.step(0.04 + 1.5e-8 + 3e-8, POSTURE, REFERENCE)  # 3e-8 late
    # accumulated time (t += Ts) stays inside: 10000 sums of 0.02
    ctrl, t = controller(), 0.0
    for _ in range(10000):
        ctrl.step(t, POSTURE, REFERENCE)
        t += TS
    assert ctrl.samples == 10000


def test_a_missed_sample_is_bridged_by_stepping_it():
    # the documented way over a gap: one step per missed sample, with the
    # last measurement; the result is a controller that saw every sample
    bridged, every = controller(), controller()
    bridged.step(0.0, POSTURE, REFERENCE)
    with pytest.raises(ValueError, match=r"2 samples missed"):
        bridged.step(0.06, POSTURE, REFERENCE)
    for k in (1, 2):
        bridged.step(k * TS, POSTURE, REFERENCE)
    for k in range(3):
        every.step(k * TS, POSTURE, REFERENCE)
    assert bridged.step(0.06, POSTURE, REFERENCE) == every.step(
        0.06, POSTURE, REFERENCE)


def test_reset_forgets_the_last_time():
    ctrl = controller()
    ctrl.step(5.0, POSTURE, REFERENCE)
    ctrl.reset()
    assert ctrl.last_time is None and ctrl.samples == 0
    np.testing.assert_allclose(ctrl.step(1.0, POSTURE, REFERENCE),
                               first_commands(), atol=1e-12)


@pytest.mark.parametrize("posture, reference, error, pattern", [
    ((0.2, 3.0), REFERENCE, ValueError,
     r"^measured_posture: expected 3 entries, got an array of shape \(2,\)"),
    ((0.2, 3.0, 1.0, 0.0), REFERENCE, ValueError,
     r"^measured_posture: expected 3 entries"),
    ([[0.2, 3.0, 1.0]], REFERENCE, ValueError,
     r"^measured_posture: expected 3 entries, got an array of shape \(1, 3\)"),
    ((0.2, float("nan"), 1.0), REFERENCE, ValueError,
     r"^measured_posture: has non-finite entries"),
    ((0.2, "north", 1.0), REFERENCE, TypeError,
     r"^measured_posture: expected 3 numbers"),
    (POSTURE, (0.0, 2.0, 0.0, 2.0), ValueError,
     r"^reference: expected 5 entries, got an array of shape \(4,\)"),
    (POSTURE, (0.0, 2.0, 0.0, 2.0, 0.5, 0.0), ValueError,
     r"^reference: expected 5 entries"),
    (POSTURE, (0.0, 2.0, 0.0, float("inf"), 0.5), ValueError,
     r"^reference: has non-finite entries"),
    (POSTURE, None, TypeError, r"^reference: expected 5 numbers"),
])
def test_inputs_of_the_wrong_length_are_named(posture, reference, error,
                                               pattern):
    ctrl = controller()
    ctrl.step(0.0, POSTURE, REFERENCE)
    before = snapshot(ctrl)
    with pytest.raises(error, match=pattern):
        ctrl.step(TS, posture, reference)
    assert_unchanged(ctrl, before)
    fresh = controller()
    with pytest.raises(error, match=pattern):
        fresh.step(0.0, posture, reference)
    assert fresh.last_time is None
    np.testing.assert_allclose(fresh.step(0.0, POSTURE, REFERENCE),
                               first_commands(), atol=1e-12)


# ---- state files -----------------------------------------------------------

def saved(tmp_path, steps=3):
    ctrl = controller()
    for k in range(steps):
        ctrl.step(k * TS, POSTURE, REFERENCE)
    path = tmp_path / "state.json"
    ctrl.save(path)
    return ctrl, path


def test_the_file_carries_the_last_time(tmp_path):
    first, path = saved(tmp_path)
    content = json.loads(path.read_text())
    assert content["format"] == STATE_FORMAT
    assert content["time"] == 2 * TS
    second = controller()
    second.load(path)
    assert second.last_time == first.last_time == 0.04
    with pytest.raises(ValueError, match=r"repeats the previous sample"):
        second.step(0.04, POSTURE, REFERENCE)
    assert second.step(0.06, POSTURE, REFERENCE) == first.step(
        0.06, POSTURE, REFERENCE)


def test_a_file_saved_before_the_first_step_has_no_time(tmp_path):
    path = tmp_path / "state.json"
    controller().save(path)
    assert json.loads(path.read_text())["time"] is None
    ctrl = controller()
    ctrl.load(path)
    assert ctrl.last_time is None
    ctrl.step(42.0, POSTURE, REFERENCE)


def test_a_version_1_file_loads_without_a_time(tmp_path):
    first, path = saved(tmp_path)
    content = json.loads(path.read_text())
    content["format"] = "mrac_control.twr.TrackingController/1"
    del content["time"]
    path.write_text(json.dumps(content))
    ctrl = controller()
    ctrl.load(path)
    assert ctrl.samples == 3 and ctrl.last_time is None
    np.testing.assert_array_equal(ctrl.state["mrac"], first.state["mrac"])


def edited(path, edit):
    content = json.loads(path.read_text())
    edit(content)
    return json.dumps(content)


def set_gain(value):
    return lambda c: c["state"]["mrac"].__setitem__(0, value)


def set_law(key, value):
    return lambda c: c["law"].__setitem__(key, value)


def set_fingerprint(value):
    return lambda c: c["law"]["blocks"][0]["fingerprint"].__setitem__(0,
                                                                      value)


@pytest.mark.parametrize("edit, reason", [
    (set_gain("1"), r"state\['mrac'\]\[0\]: expected a real number, got str"),
    (set_gain(True), r"state\['mrac'\]\[0\]: expected a real number, got "
                     r"bool"),
    (set_gain(None), r"state\['mrac'\]\[0\]: expected a real number"),
    (set_gain([1.0]), r"state\['mrac'\]\[0\]: expected a real number, got "
                      r"list"),
    (set_gain(10 ** 400), r"state\['mrac'\]: an entry is too large"),
    (lambda c: c["state"].__setitem__("mrac", "1,0,0"),
     r"state\['mrac'\]: expected a list of numbers, got str"),
    (lambda c: c["state"].__setitem__("mrac", {"0": 1.0}),
     r"state\['mrac'\]: expected a list of numbers, got dict"),
    (lambda c: c.__setitem__("samples", "3"), r"'samples' must be an integer"),
    (lambda c: c.__setitem__("samples", True), r"'samples' must be an "
                                               r"integer"),
    (lambda c: c.__setitem__("time", "0.04"), r"'time': expected a real "
                                              r"number, got str"),
    (lambda c: c.__setitem__("time", False), r"'time': expected a real "
                                             r"number, got bool"),
    (lambda c: c.pop("time"), r"'time' is missing"),
    (set_law("sample_time", "0.02"), r"law 'sample_time': expected a real "
                                     r"number, got str"),
    (set_law("sample_time", True), r"law 'sample_time': expected a real "
                                   r"number, got bool"),
    (set_fingerprint("0.1"), r"fingerprint of 'refmodel'\[0\]: expected a "
                             r"real number, got str"),
    (set_fingerprint(True), r"fingerprint of 'refmodel'\[0\]: expected a "
                            r"real number, got bool"),
    (lambda c: c["law"]["blocks"].__setitem__(0, "refmodel"),
     r"blocks or state names differ"),
    (lambda c: c.__setitem__("law", []), r"no description of its law"),
])
def test_a_file_with_a_value_that_is_not_a_number_is_refused(tmp_path, edit,
                                                             reason):
    ctrl, path = saved(tmp_path)
    path.write_text(edited(path, edit))
    target = controller()
    target.step(7.0, POSTURE, REFERENCE)
    before = snapshot(target)
    with pytest.raises(ValueError) as info:
        target.load(path)
    message = str(info.value)
    assert message.startswith(f"path: cannot read a controller state from "
                              f"{str(path)!r}: ")
    assert re.search(reason, message), message
    assert_unchanged(target, before)


def unreadable_files():
    deep = "[" * 100000 + "]" * 100000
    return [
        ("missing", None, r"No such file"),
        ("not-json", "{not json", r"Expecting property name"),
        ("empty", "", r"Expecting value"),
        ("deeply-nested", deep, r"recursion"),
        ("deeply-nested-object", '{"a": ' * 100000 + "1" + "}" * 100000,
         r"recursion"),
        ("a-list", "[1, 2, 3]", r"not a state file .* \(found 'list'\)"),
        ("a-number", "3", r"not a state file .* \(found 'int'\)"),
        ("other-format", json.dumps({"format": "something/9"}),
         r"not a state file .* \(found 'something/9'\)"),
        ("binary", b"\xff\xfe\x00\x81", r"codec can't decode"),
    ]


@pytest.mark.parametrize("name, text, reason", unreadable_files(),
                         ids=[case[0] for case in unreadable_files()])
def test_any_unreadable_file_gives_the_same_value_error(tmp_path, name, text,
                                                        reason):
    path = tmp_path / f"{name}.json"
    if isinstance(text, bytes):
        path.write_bytes(text)
    elif text is not None:
        path.write_text(text)
    ctrl = controller()
    before = snapshot(ctrl)
    with pytest.raises(ValueError) as info:
        ctrl.load(path)
    assert type(info.value) is ValueError
    message = str(info.value)
    assert message.startswith(f"path: cannot read a controller state from "
                              f"{str(path)!r}: ")
    assert re.search(reason, message, flags=re.IGNORECASE), message
    assert_unchanged(ctrl, before)


def test_a_directory_is_an_unreadable_file(tmp_path):
    with pytest.raises(ValueError, match=r"^path: cannot read a controller "
                                         r"state from"):
        controller().load(tmp_path)


def test_an_input_that_no_block_produces_is_named():
    # a block reading no input in its output (D = 0, as a reference
    # model) could be ordered anyway; its missing input is named instead
    import control as ct
    from mrac_control.twr.stepping import _order

    ref = ct.ss(-1.0, 1.0, 1.0, 0.0, inputs="nowhere", outputs="y",
                name="ref")
    with pytest.raises(ValueError, match=r"^source: no block produces the "
                                         r"inputs \['nowhere'\]$"):
        _order([ref], known=["u_b"])
    assert _order([ref], known=["nowhere"]) == [ref]
