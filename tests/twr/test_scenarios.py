"""Named scenarios: initial errors by hand, registry and lookup."""

import numpy as np
import pytest

from mrac_control.twr import (SCENARIOS, Scenario, get_scenario,
                              paper_scenario)


@pytest.mark.parametrize("name, error", [
    # A at (0.2, 3) heading 90 deg, B at (0, 2) heading 0: the offset
    # (-0.2, -1) in A's frame is (-1, 0.2)
    ("paper", (-1.0, 0.2, -np.pi / 2)),
    ("line", (-1.0, 0.2, -np.pi / 2)),
    # A at (0, -1) heading 90 deg: B is 3 m straight ahead
    ("circle_far", (3.0, 0.0, -np.pi / 2)),
    # A at (0.2, 3) heading 180 deg: rotated by pi the offset is (0.2, 1)
    ("circle_reversed", (0.2, 1.0, -np.pi)),
])
def test_initial_errors(name, error):
    scenario = get_scenario(name)
    assert isinstance(scenario, Scenario)
    assert scenario.name == name
    np.testing.assert_allclose(scenario.initial_error(), error, atol=1e-12)
    scenario.check()


def test_reference_motions():
    paper = paper_scenario()
    for name in ("circle_far", "circle_reversed"):
        other = get_scenario(name)
        assert (other.u_b, other.r_b, other.posture_b) == \
            (paper.u_b, paper.r_b, paper.posture_b)
        np.testing.assert_array_equal(other.Am, paper.Am)
        np.testing.assert_array_equal(other.K1_0, paper.K1_0)
    line = get_scenario("line")
    assert line.operating_point() == (2.0, 0.0)


def test_each_call_returns_a_new_scenario():
    first = get_scenario("line")
    first.posture_a = (9.0, 9.0, 0.0)
    assert get_scenario("line").posture_a != (9.0, 9.0, 0.0)


def test_scenario_object_passes_through():
    scenario = paper_scenario().replace(name="mine")
    assert get_scenario(scenario) is scenario


def test_registry_names():
    assert set(SCENARIOS) == {"paper", "line", "circle_far",
                              "circle_reversed"}


def test_unknown_name():
    with pytest.raises(ValueError, match=r"^scenario: unknown name 'oval'"):
        get_scenario("oval")


def test_wrong_type():
    with pytest.raises(TypeError, match=r"^scenario: expected a name"):
        get_scenario(3)
