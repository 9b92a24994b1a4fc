"""Waypoint paths: their times, the boundary of equal times."""

import numpy as np
import pytest

from mrac_control.twr.trajectories import circle, figure_eight, waypoint_path

POINTS = [(0.0, 0.0), (3.0, 4.0), (6.0, 0.0)]


def test_equal_times_are_refused_and_the_times_are_shifted_to_zero():
    with pytest.raises(ValueError, match=r"^times: must be strictly increasing; "
                       r"times\[2\] = 2.0 after times\[1\] = 2.0"):
        waypoint_path(POINTS, [1.0, 2.0, 2.0])
    path = waypoint_path(POINTS, [1.0, 2.0, 4.0])
    assert path.duration == pytest.approx(3.0)
    np.testing.assert_allclose(path.position(np.array([0.0, 1.0, 3.0])).T,
                               POINTS, atol=1e-12)


def test_speed_gives_the_times_of_the_chords():
    path = waypoint_path(POINTS, speed=2.5)
    # chords of 5 m each at 2.5 m/s: the knots at 0, 2 and 4 s
    assert path.duration == pytest.approx(4.0)
    np.testing.assert_allclose(path.position(np.array([2.0])).T, [POINTS[1]],
                               atol=1e-12)
    with pytest.raises(ValueError, match="^points: waypoints 1 and 2 coincide"):
        waypoint_path([(0.0, 0.0), (1.0, 0.0), (1.0, 0.0)])


@pytest.mark.parametrize("make", [
    lambda: circle(center=(1.0, -2.0), radius=3.0, speed=1.5, start_angle=0.4),
    lambda: circle(radius=2.0, speed=1.0, clockwise=True),
    lambda: figure_eight(center=(0.5, 0.5), half_width=4.0, half_height=2.0,
                         period=20.0),
])
def test_velocity_and_acceleration_are_the_derivatives_of_the_path(make):
    path = make()
    t = np.array([0.3, 2.0, 7.7])
    h = 1e-5
    np.testing.assert_allclose(
        path.velocity(t), (path.position(t + h) - path.position(t - h)) / (2 * h),
        rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(
        path.acceleration(t),
        (path.velocity(t + h) - path.velocity(t - h)) / (2 * h),
        rtol=1e-6, atol=1e-7)
