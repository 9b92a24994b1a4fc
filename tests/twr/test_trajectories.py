"""Earth-fixed trajectories, differential flatness and feasibility."""

import control as ct
import numpy as np
import pytest

from mrac_control.twr import (RobotOptions, check_feasibility, circle,
                              figure_eight, simulate, straight_line,
                              trajectory_scenario, unicycle, waypoint_path)
from mrac_control.twr.models.posture import wrap_angle

POINTS = [(0, 0), (5, 0), (8, 3), (8, 8), (4, 10), (0, 7)]


def drive_reference_robot(trajectory, dt, horizon=None):
    """Integrate robot B (eqs. 6-8) on u_b, r_b sampled every dt.

    As `simulate` does, the inputs are given on a grid and interpolated
    linearly; the solver tolerances (1e-10) make its own error
    negligible, so what remains is the interpolation error, O(dt^2).
    """
    T = trajectory.duration if horizon is None else horizon
    t = np.linspace(0.0, T, int(round(T / dt)) + 1)
    U = np.vstack([trajectory.u_b(t), trajectory.r_b(t)])
    resp = ct.input_output_response(
        unicycle("b"), t, U, trajectory.initial_posture(),
        solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
    return t, resp.outputs


def path_error(trajectory, dt):
    t, posture = drive_reference_robot(trajectory, dt)
    return float(np.hypot(*(np.asarray(posture[:2])
                            - trajectory.position(t))).max())


# -- flat outputs against hand computation -----------------------------

def test_circle_is_the_papers_reference_robot():
    path = circle((0, 6), 4, 2)
    t = np.linspace(0, 20, 7)
    np.testing.assert_allclose(path.u_b(t), 2.0)
    np.testing.assert_allclose(path.r_b(t), 0.5)  # v / rho
    assert path.initial_posture() == pytest.approx((0.0, 2.0, 0.0), abs=1e-12)
    assert path.duration == pytest.approx(2 * np.pi * 4 / 2)
    cw = circle((0, 0), 2, 1, start_angle=0.0, clockwise=True)
    np.testing.assert_allclose(cw.r_b(t), -0.5)
    assert cw.initial_posture() == pytest.approx((2.0, 0.0, -np.pi / 2))


def test_straight_line():
    path = straight_line((1, 2), np.pi / 6, 1.5, 4.0)
    assert path.position(2.0) == pytest.approx(
        [1 + 3 * np.cos(np.pi / 6), 2 + 3 * np.sin(np.pi / 6)])
    np.testing.assert_allclose(path.u_b(np.linspace(0, 4, 5)), 1.5)
    np.testing.assert_allclose(path.r_b(np.linspace(0, 4, 5)), 0.0)
    with pytest.raises(ValueError, match="^t"):
        path.u_b(4.5)  # past its end


def test_figure_eight_by_hand():
    a, b, T = 4.0, 2.0, 30.0
    w = 2 * np.pi / T
    path = figure_eight((1, -1), a, b, T)
    # t = 0: at the centre, velocity (a w, 2 b w)
    assert path.initial_posture() == pytest.approx(
        (1.0, -1.0, np.arctan2(2 * b, a)))
    assert path.u_b(0.0) == pytest.approx(w * np.hypot(a, 2 * b))
    # tip (w t = pi / 2): r = -a w / (2 b); lobe top (w t = pi / 4):
    # r = -4 sqrt(2) b w / a
    assert path.r_b(T / 4) == pytest.approx(-a * w / (2 * b))
    assert path.r_b(T / 8) == pytest.approx(-4 * np.sqrt(2) * b * w / a)
    # periodic: the second lap repeats the first
    np.testing.assert_allclose(path.position(np.array([3.0, 33.0])).T[0],
                               path.position(np.array([3.0, 33.0])).T[1])


@pytest.mark.parametrize("path", [figure_eight(), waypoint_path(POINTS),
                                  waypoint_path(POINTS, closed=True)],
                         ids=["eight", "waypoints", "closed"])
def test_yaw_rate_is_the_derivative_of_the_heading(path):
    # r_b from the flatness formula against a central difference of the
    # unwrapped heading atan2(y', x') (independent of the formula).
    t = np.linspace(0.05, path.duration - 0.05, 400)
    h = 1e-5
    dpsi = wrap_angle(path.heading(t + h) - path.heading(t - h)) / (2 * h)
    np.testing.assert_allclose(path.r_b(t), dpsi, atol=1e-6)
    # and u_b is the length of the numerical velocity
    dp = (path.position(t + h) - path.position(t - h)) / (2 * h)
    np.testing.assert_allclose(path.u_b(t), np.hypot(*dp), rtol=1e-8)


# -- the flatness conversion reproduces the path -----------------------

@pytest.mark.parametrize("path", [figure_eight(), waypoint_path(POINTS),
                                  waypoint_path(POINTS, closed=True),
                                  circle((0, 6), 4, 2)],
                         ids=["eight", "waypoints", "closed", "circle"])
def test_reference_robot_reproduces_the_path_under_1_mm(path):
    # On the 0.01 s grid `simulate` uses, the robot driven by the
    # computed u_b(t), r_b(t) stays within 1 mm of the spline.
    assert path_error(path, 0.01) < 1e-3


def test_flatness_error_is_the_second_order_input_interpolation():
    # Why 0.01 s suffices: with the solver at 1e-10 the only error left
    # is the linear interpolation of the sampled inputs, O(dt^2). On the
    # smooth figure eight halving dt must cut the error by 4 -- were the
    # flatness formulas wrong, the error would not shrink with dt. The
    # error at 0.01 s is then that of 0.04 s over 16, far under 1 mm.
    # (On a waypoint spline r_b is only continuous -- r_b' jumps at the
    # waypoints -- so its error is O(dt^2) but not as regular.)
    path = figure_eight()
    e4, e2 = path_error(path, 0.04), path_error(path, 0.02)
    assert 3.5 < e4 / e2 < 4.5
    assert e4 / 16 < 1e-3 / 10
    # constant inputs (the circle) are interpolated exactly: what is left
    # is the solver's error, the same for any grid
    c = circle((0, 6), 4, 2)
    assert path_error(c, 0.08) < 1e-7 and path_error(c, 0.02) < 1e-7


def test_scenario_from_trajectory_drives_robot_b_on_the_path():
    path = waypoint_path(POINTS)
    scenario = trajectory_scenario(path, offset=(0.3, -0.2, 0.1), horizon=8.0)
    assert scenario.posture_a == pytest.approx(
        np.add(path.initial_posture(), (0.3, -0.2, 0.1)))
    resp = simulate(scenario)
    err = np.hypot(resp.outputs[3] - path.position(resp.time)[0],
                   resp.outputs[4] - path.position(resp.time)[1])
    assert err.max() < 1e-3
    with pytest.raises(ValueError, match="^horizon"):
        trajectory_scenario(path, horizon=path.duration + 1)


def test_the_reference_model_starts_at_the_initial_posture_error():
    # robot B starts at (0, -4) heading 0 on the circle; A is offset by
    # (0.2, 1.0, pi/2), so it heads pi/2 from (0.2, -3): B - A = (-0.2,
    # -1.0) in the earth frame, seen from a robot facing +y: x_e = -1.0
    # (behind), y_e = 0.2 (to its left, -x), psi_e = -pi/2
    path = circle(radius=4.0, speed=0.8)
    assert path.initial_posture() == pytest.approx((0.0, -4.0, 0.0))
    scenario = trajectory_scenario(path, offset=(0.2, 1.0, np.pi / 2))
    np.testing.assert_allclose(scenario.xm0, [-1.0, 0.2, -np.pi / 2],
                               atol=1e-12)
    # a heading offset of 3 pi / 2 is wrapped to -pi / 2 as well
    turned = trajectory_scenario(path, offset=(0.0, 0.0, 1.5 * np.pi))
    np.testing.assert_allclose(turned.xm0, [0.0, 0.0, np.pi / 2],
                               atol=1e-12)
    # given, it is kept
    zero = trajectory_scenario(path, offset=(0.2, 1.0, 0.0), xm0=np.zeros(3))
    np.testing.assert_array_equal(zero.xm0, np.zeros(3))


# -- waypoint paths ----------------------------------------------------

def test_waypoint_path_interpolates_points_and_times():
    times = [0, 4, 7, 12, 16, 20]
    path = waypoint_path(POINTS, times)
    np.testing.assert_allclose(path.position(np.array(times, float)).T,
                               POINTS, atol=1e-12)
    assert path.duration == 20
    # shifted times: the first waypoint is at t = 0
    shifted = waypoint_path(POINTS, np.add(times, 100.0))
    np.testing.assert_allclose(shifted.position(7.0), path.position(7.0))


def test_waypoint_times_from_speed():
    # chord lengths 5, sqrt(18), 5, sqrt(20), 5 at 2 m/s
    path = waypoint_path(POINTS, speed=2.0)
    length = 5 + np.sqrt(18) + 5 + np.sqrt(20) + 5
    assert path.duration == pytest.approx(length / 2)
    assert path.position(5 / 2) == pytest.approx([5, 0])


def test_closed_path_is_smooth_at_the_seam():
    path = waypoint_path(POINTS, closed=True)
    T = path.duration
    for f in (path.position, path.velocity, path.acceleration):
        np.testing.assert_allclose(f(0.0), f(T), atol=1e-9)
    np.testing.assert_allclose(path.position(T + 1.0), path.position(1.0),
                               atol=1e-12)
    # a repeated first point at the end is accepted, not doubled
    again = waypoint_path(POINTS + [POINTS[0]], closed=True)
    assert again.duration == pytest.approx(T)


@pytest.mark.parametrize("kwargs, name", [
    ({"points": [(0, 0), (1, 1), (1, 1), (2, 0)]}, "points"),
    ({"points": [(0, 0)]}, "points"),
    ({"points": [(0, 0), (1, 0)], "closed": True}, "points"),
    ({"points": [(0, 0, 0), (1, 0, 0)]}, "points"),
    ({"points": [(0, 0), (np.nan, 1)]}, "points"),
    ({"points": [(0, 0), (1, 0), (2, 1)], "times": [0, 1, 1]}, "times"),
    ({"points": [(0, 0), (1, 0), (2, 1)], "times": [0, 2, 1]}, "times"),
    ({"points": [(0, 0), (1, 0), (2, 1)], "times": [0, 1]}, "times"),
    ({"points": [(0, 0), (1, 0)], "speed": 0.0}, "speed"),
    # there and back: the spline stops at the turn, heading undefined
    ({"points": [(0, 0), (1, 0), (0, 0)]}, "points"),
])
def test_bad_waypoints(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        waypoint_path(**kwargs)


def test_bad_shapes_name_the_argument():
    with pytest.raises(ValueError, match="^radius"):
        circle(radius=0.0)
    with pytest.raises(ValueError, match="^period"):
        figure_eight(period=-1.0)
    with pytest.raises(ValueError, match="^center"):
        figure_eight(center=(0, 0, 0))
    with pytest.raises(TypeError, match="^trajectory"):
        trajectory_scenario("eight")
    with pytest.raises(TypeError, match="^posture_a"):
        trajectory_scenario(figure_eight(), posture_a=(0, 0, 0))
    with pytest.raises(TypeError, match="^Qx"):
        trajectory_scenario(figure_eight(), Qx=1.0)


# -- feasibility -------------------------------------------------------

def test_feasibility_of_the_papers_circle_by_hand():
    path = circle((0, 6), 4, 2)
    # wheels (2 +- 0.2 * 0.5) / 0.1 = 21, 19 rad/s
    ok = check_feasibility(path, max_speed=2.5, max_yaw_rate=0.6,
                           robot=RobotOptions(0.1, 0.4, max_wheel_speed=22))
    assert ok.feasible and bool(ok)
    assert ok.peaks["wheel_speed"] == pytest.approx(21.0)
    tight = check_feasibility(path, robot=RobotOptions(
        0.1, 0.4, max_wheel_speed=22, slip=0.9))  # 21 / 0.9 = 23.3
    assert not tight.feasible
    assert tight.peaks["wheel_speed"] == pytest.approx(21 / 0.9)
    (v,) = tight.violations  # everywhere: one stretch, the whole lap
    assert v.constraint == "wheel_speed"
    assert (v.t_start, v.t_end) == pytest.approx((0.0, path.duration))
    assert "wheel_speed" in str(tight)


def test_feasibility_says_where_the_figure_eight_turns_too_fast():
    a, b, T = 4.0, 2.0, 30.0
    path = figure_eight(half_width=a, half_height=b, period=T)
    w = 2 * np.pi / T
    limit = 4 * np.sqrt(2) * b * w / a  # |r_b| at the tops of the lobes
    report = check_feasibility(path, max_yaw_rate=0.95 * limit,
                               output_spacing=0.001)
    assert not report.feasible
    # one stretch around each lobe top t = T/8, 3T/8, 5T/8, 7T/8
    assert len(report.violations) == 4
    for v, top in zip(report.violations, T / 8 * np.array([1, 3, 5, 7])):
        assert v.constraint == "yaw_rate"
        assert v.t_start < top < v.t_end
        assert v.t_start <= v.t_peak <= v.t_end
        assert v.peak == pytest.approx(abs(path.r_b(v.t_peak)))
        assert tuple(v.start) == pytest.approx(tuple(path.position(v.t_start)))
    # the path is symmetric (y -> -y under t -> T/2 - t, x -> -x under
    # t -> t + T/2): the peaks sit at t_p, T/2 - t_p, T/2 + t_p, T - t_p
    t_p = report.violations[0].t_peak
    np.testing.assert_allclose([v.t_peak for v in report.violations],
                               [t_p, T / 2 - t_p, T / 2 + t_p, T - t_p],
                               atol=2e-3)
    assert check_feasibility(path, max_yaw_rate=report.peaks["yaw_rate"]
                             * 1.001).feasible


def test_feasibility_bad_limits():
    with pytest.raises(ValueError, match="^max_speed"):
        check_feasibility(figure_eight(), max_speed=0.0)
    with pytest.raises(ValueError, match="^max_yaw_rate"):
        check_feasibility(figure_eight(), max_yaw_rate=-1.0)
    with pytest.raises(TypeError, match="^robot"):
        check_feasibility(figure_eight(), robot=20.0)
    # an open path cannot be checked past its end; the message names
    # the horizon
    path = waypoint_path(POINTS)
    with pytest.raises(ValueError, match="^horizon"):
        check_feasibility(path, horizon=path.duration + 1.0)


# ----------------------------------------------------------------------
# Waypoint paths: their times, the boundary of equal times.

CHORD_POINTS = [(0.0, 0.0), (3.0, 4.0), (6.0, 0.0)]


def test_equal_times_are_refused_and_the_times_are_shifted_to_zero():
    with pytest.raises(ValueError, match=r"^times: must be strictly increasing; "
                       r"times\[2\] = 2.0 after times\[1\] = 2.0"):
        waypoint_path(CHORD_POINTS, [1.0, 2.0, 2.0])
    path = waypoint_path(CHORD_POINTS, [1.0, 2.0, 4.0])
    assert path.duration == pytest.approx(3.0)
    np.testing.assert_allclose(path.position(np.array([0.0, 1.0, 3.0])).T,
                               CHORD_POINTS, atol=1e-12)


def test_speed_gives_the_times_of_the_chords():
    path = waypoint_path(CHORD_POINTS, speed=2.5)
    # chords of 5 m each at 2.5 m/s: the knots at 0, 2 and 4 s
    assert path.duration == pytest.approx(4.0)
    np.testing.assert_allclose(path.position(np.array([2.0])).T, [CHORD_POINTS[1]],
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
