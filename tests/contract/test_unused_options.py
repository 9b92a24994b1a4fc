"""Options that were accepted and silently unused (issue 21, item 5).

Each is now refused with a ValueError naming the option and the option
it needs, except a quantisation step larger than its signal, which can
only be seen after the run and gives a RuntimeWarning naming the signal.
"""

import warnings

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr


# ---- mit_rule_law(alpha=...) needs normalised=True --------------------------

def test_alpha_without_normalised_is_refused():
    with pytest.raises(ValueError, match=r"^alpha: used only by the "
                                         r"normalised rule; pass "
                                         r"normalised=True with alpha=0\.5"):
        mc.mit_rule_law(2.0, alpha=0.5)
    with pytest.raises(ValueError, match=r"^alpha: used only by the "
                                         r"normalised rule"):
        mc.mit_rule_law(2.0, normalised=False, alpha=1.0)


def test_a_bad_alpha_is_named_for_its_value_first():
    with pytest.raises(ValueError, match=r"^alpha: must be > 0"):
        mc.mit_rule_law(2.0, alpha=0.0)


def test_alpha_with_normalised_sets_the_normalisation():
    # theta1' = -gamma sgn(b) r_f e / N, theta2' = gamma sgn(b) y_f e / N
    # with N = alpha + r_f^2 + y_f^2; r_f = y_f = 1, e = y - y_m = 1,
    # gamma = sgn(b) = 1: N = 3 + 1 + 1 = 5, so (-0.2, 0.2).
    law = mc.mit_rule_law(2.0, normalised=True, alpha=3.0)
    derivative = law.dynamics(0.0, [1.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(derivative[2:], [-0.2, 0.2], rtol=1e-12)
    # the default alpha is 1 (N = 3), with or without naming it
    for law in (mc.mit_rule_law(2.0, normalised=True),
                mc.mit_rule_law(2.0, normalised=True, alpha=None)):
        derivative = law.dynamics(0.0, [1.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0])
        np.testing.assert_allclose(derivative[2:], [-1 / 3, 1 / 3],
                                   rtol=1e-12)


def test_the_plain_rule_is_unchanged():
    # N = 1: (-1, 1) at the same point
    law = mc.mit_rule_law(2.0)
    derivative = law.dynamics(0.0, [1.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(derivative[2:], [-1.0, 1.0], rtol=1e-12)


# ---- RobotOptions(initial_velocity=...) needs time_constant -----------------

@pytest.mark.parametrize("velocity", [(1.0, 0.0), (0.0, -0.2), (2.0, 0.5)])
def test_initial_velocity_without_a_lag_is_refused(velocity):
    with pytest.raises(ValueError, match=r"^initial_velocity: .* is the "
                                         r"initial state of the velocity "
                                         r"lag and needs time_constant"):
        twr.RobotOptions(initial_velocity=velocity)


def test_dropping_the_lag_of_options_with_a_velocity_is_refused():
    opts = twr.RobotOptions(time_constant=0.2, initial_velocity=(1.0, 0.0))
    with pytest.raises(ValueError, match=r"^initial_velocity: .*needs "
                                         r"time_constant"):
        opts.replace(time_constant=None)


def test_initial_velocity_with_a_lag_starts_the_lag_there():
    opts = twr.RobotOptions(time_constant=0.2, initial_velocity=(1.0, 0.25))
    np.testing.assert_array_equal(opts.initial_state((0.0, 1.0, 2.0)),
                                  [0.0, 1.0, 2.0, 1.0, 0.25])
    # the default (0, 0), at rest, needs no lag
    assert twr.RobotOptions(initial_velocity=(0.0, 0.0)).check() \
        .initial_velocity == (0.0, 0.0)


# ---- RobotOptions(saturation='scale') needs max_wheel_speed -----------------

def test_scale_without_a_limit_is_refused():
    with pytest.raises(ValueError, match=r"^saturation: 'scale' needs "
                                         r"max_wheel_speed"):
        twr.RobotOptions(saturation="scale")
    opts = twr.RobotOptions(max_wheel_speed=20.0, saturation="scale")
    with pytest.raises(ValueError, match=r"^saturation: 'scale' needs "
                                         r"max_wheel_speed"):
        opts.replace(max_wheel_speed=None)


def test_scale_with_a_limit_and_clip_without_one_are_accepted():
    assert twr.RobotOptions(max_wheel_speed=20.0, saturation="scale") \
        .check().saturation == "scale"
    assert twr.RobotOptions(saturation="clip").check().max_wheel_speed is None


# ---- a quantisation step larger than the signal it rounds -------------------

def test_a_step_larger_than_the_position_warns_and_names_it():
    # in 1 s robot A stays within a few metres of (0.2, 3): |x_a| < 50,
    # so a 100 m step reads x_a as 0 at every sample
    with pytest.warns(RuntimeWarning, match=r"^quantization: the step 100 "
                                            r"of 'x_a' is larger than the "
                                            r"signal it rounds") as record:
        resp = twr.simulate(twr.paper_scenario(), horizon=1.0, sample_time=0.02,
                            quantization={"x_a": 100.0})
    assert len(record) == 1
    x_a = resp.samples.inputs[resp.samples.input_labels.index("x_a")]
    assert x_a.size == 50
    np.testing.assert_array_equal(x_a, 0.0)


def test_steps_smaller_than_the_signals_do_not_warn():
    # 1 mm and 1 mrad against positions of metres and a heading of pi/2
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        twr.simulate(twr.paper_scenario(), horizon=1.0, sample_time=0.02,
                     quantization={"x_a": 1e-3, "y_a": 1e-3, "psi_a": 1e-3})


def test_the_check_is_in_the_generic_sampled_mode():
    # an integrator x' = u under u = -y from x0 = 0.3: a step of 1 is
    # larger than |y|, so y is read as 0, u = 0 and x stays at 0.3
    plant = ct.ss(0.0, 1.0, 1.0, 0.0, inputs="u", outputs="y", states="x")
    controller = ct.ss([], [], [], -1.0, inputs="y", outputs="u", dt=0.1)
    with pytest.warns(RuntimeWarning, match=r"the step 1 of 'y' is larger "
                                            r"than the signal it rounds "
                                            r"\(\|y\| <= 0\.3 over the run\)"):
        resp = mc.simulate(mc.sampled_system(plant, controller,
                                             quantization={"y": 1.0}),
                           np.linspace(0.0, 1.0, 11), 0.0, [0.3],
                           rtol=1e-8, atol=1e-10)
    np.testing.assert_array_equal(resp.samples.inputs[0], 0.0)
