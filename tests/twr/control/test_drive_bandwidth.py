"""The drive's acceleration in CommandLimits and mrac_integral's design.

Hand numbers: the shipped caster robot's two wheel servos give 2 N m
each at a 0.1 m rim to 6 kg, 2 * 2 / (0.1 * 6) = 6.667 m/s^2, its
bandwidth at a 1 m/s limit 6.667 1/s; the Husky's four give 50 N m at
0.17775 m to 50.003 kg, 22.50 m/s^2. Bryson's rule with ERROR_SCALE =
0.1 puts each channel's fastest pole near (its input scale) / 0.1.
"""

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.control.adaptive_integral import (
    ERROR_SCALE, integral_augmented_model, integral_design_weights)
from mrac_control.twr.physics import DriveGeometry

CASTER_ACCELERATION = 2 * 2.0 / (0.1 * 6.0)


def test_limits_bandwidth_is_acceleration_over_speed():
    limits = twr.CommandLimits(1.0, 5.0, acceleration=CASTER_ACCELERATION)
    assert limits.bandwidth == pytest.approx(6.6667, rel=1e-4)
    assert twr.CommandLimits(1.0, 5.0).bandwidth == np.inf


def test_limits_refuse_a_bad_acceleration():
    with pytest.raises(ValueError, match="^acceleration"):
        twr.CommandLimits(1.0, 5.0, acceleration=-1.0)


def test_drive_geometry_acceleration_from_the_motors():
    caster = DriveGeometry(0.1, 0.4, 0.0, ("l",), ("r",), (1.0, 1.0), 1.0,
                           5.0, 2.0, 6.0)
    assert caster.max_acceleration == pytest.approx(CASTER_ACCELERATION)
    husky = DriveGeometry(0.17775, 0.5708, 0.512, ("a", "b"), ("c", "d"),
                          (1.0,) * 4, 1.0, 2.0, 50.0, 50.003)
    assert husky.max_acceleration == pytest.approx(22.50, abs=0.01)


def test_design_weights_bounded_by_the_drive():
    fastest = CASTER_ACCELERATION * ERROR_SCALE  # 0.667 m/s and rad/s
    _, R, _ = integral_design_weights(
        twr.CommandLimits(1.0, 5.0, acceleration=CASTER_ACCELERATION))
    np.testing.assert_allclose(R, np.diag([1 / fastest ** 2] * 2))
    # without the acceleration, or a drive faster than the design: Bryson
    for limits in (twr.CommandLimits(1.0, 5.0),
                   twr.CommandLimits(1.0, 2.0, acceleration=22.5)):
        _, R, _ = integral_design_weights(limits)
        np.testing.assert_allclose(
            R, np.diag([1.0, 1 / limits.turn_rate ** 2]))


def test_design_fastest_pole_within_the_drive_bandwidth():
    limits = twr.CommandLimits(1.0, 5.0, acceleration=CASTER_ACCELERATION)
    Am, _, _ = integral_augmented_model(0.8, 0.2,
                                        *integral_design_weights(limits))
    fastest = np.max(-np.linalg.eigvals(Am).real)
    assert 0.9 * limits.bandwidth < fastest <= limits.bandwidth
    Am, _, _ = integral_augmented_model(
        0.8, 0.2, *integral_design_weights(twr.CommandLimits(1.0, 5.0)))
    assert np.max(-np.linalg.eigvals(Am).real) == pytest.approx(
        5.0 / ERROR_SCALE, rel=0.01)
