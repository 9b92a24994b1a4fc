"""The paper's scenario, field by field, as its docstring states it."""

import numpy as np
import pytest

from mrac_control import twr


def test_paper_scenario_as_documented():
    s = twr.paper_scenario()
    assert s.name == "paper"
    np.testing.assert_array_equal(s.posture_a, (0.2, 3.0, np.pi / 2))
    np.testing.assert_array_equal(s.posture_b, (0.0, 2.0, 0.0))
    assert (s.u_b, s.r_b) == (2.0, 0.5)
    np.testing.assert_array_equal(s.Am, np.diag([-10.0, -2.0, -50.0]))
    np.testing.assert_array_equal(s.Bm, np.eye(3))
    np.testing.assert_array_equal(s.Q, np.diag([100.0, 10.0, 10.0]))
    np.testing.assert_array_equal(s.K1_0, np.eye(2, 3))
    np.testing.assert_array_equal(s.K2_0, np.eye(2, 3))
    np.testing.assert_array_equal(s.xm0, np.zeros(3))
    np.testing.assert_array_equal(s.r, np.zeros(3))
    assert s.gamma_x is None and s.gamma_r is None and s.law_options == {}
    assert (s.horizon, s.output_spacing) == (30.0, 0.01)
    # the defaults of Scenario (its signature) are the paper's design
    d = twr.Scenario()
    for field in ("Am", "Bm", "Q", "K1_0", "K2_0", "xm0", "r"):
        np.testing.assert_array_equal(getattr(d, field), getattr(s, field))


@pytest.mark.parametrize("value", [True, "outward"])
def test_the_adaptation_inputs_are_the_limits_to_set_not_a_law_option(value):
    # given as a law option, nothing would drive the input: the gains of
    # a law with an undriven 'adapt' input would never move
    with pytest.raises(ValueError, match="^law_options: 'adapt_input' is "
                                         "set by the scenario's limits"):
        twr.paper_scenario().replace(law_options={"adapt_input": value})
