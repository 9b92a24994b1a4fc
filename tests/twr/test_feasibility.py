"""Feasibility of a straight line: limits at, below and above its speed."""

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.trajectories import straight_line


def test_speed_limit_boundary_and_violation_by_hand():
    path = straight_line(speed=1.5, duration=4.0)
    ok = twr.check_feasibility(path, max_speed=1.5, max_yaw_rate=0.1)
    assert ok.feasible and not ok.violations          # equal is allowed
    assert ok.peaks["speed"] == pytest.approx(1.5)
    assert ok.peaks["yaw_rate"] == pytest.approx(0.0, abs=1e-12)
    assert ok.limits == {"speed": 1.5, "yaw_rate": 0.1}
    bad = twr.check_feasibility(path, max_speed=1.0)
    assert not bad.feasible and len(bad.violations) == 1
    v = bad.violations[0]
    assert v.constraint == "speed"
    assert (v.t_start, v.t_end) == (0.0, pytest.approx(4.0))
    assert v.peak == pytest.approx(1.5) and v.limit == 1.0
    np.testing.assert_allclose(v.start, [0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(v.end, [6.0, 0.0], atol=1e-9)
    # default grid: 2000 intervals of the duration
    assert bad.time.size == 2001 and bad.time[-1] == pytest.approx(4.0)


def test_bad_arguments_name_themselves():
    path = straight_line(duration=4.0)
    with pytest.raises(TypeError, match="^trajectory: expected a Trajectory"):
        twr.check_feasibility("line")
    with pytest.raises(ValueError, match="^horizon: the trajectory ends at 4 s"):
        twr.check_feasibility(path, horizon=4.5)
    twr.check_feasibility(path, horizon=4.0)
    with pytest.raises(TypeError, match="^robot: expected a RobotOptions"):
        twr.check_feasibility(path, robot={"mass": 1})
    with pytest.raises(ValueError, match="^max_speed: must be > 0"):
        twr.check_feasibility(path, max_speed=0.0)


def test_a_scenarios_path_is_robot_bs_unicycle():
    # constant u_b = 2, r_b = 0.5 from (1, -1) heading 0.3: a circle of
    # radius 4, x = 1 + 4 (sin(0.3 + t/2) - sin 0.3), y = -1 - 4 (cos(...)
    # - cos 0.3); the trapezoidal rule is exact for psi (r constant)
    from mrac_control.twr.feasibility import _reference

    sc = twr.paper_scenario().replace(u_b=2.0, r_b=0.5,
                                      posture_b=(1.0, -1.0, 0.3))
    t = np.linspace(0.0, 3.0, 3001)
    u, r, path = _reference(sc, t)
    np.testing.assert_allclose(u, 2.0)
    np.testing.assert_allclose(r, 0.5)
    psi = 0.3 + 0.5 * t
    np.testing.assert_allclose(path[0], 1.0 + 4.0 * (np.sin(psi) - np.sin(0.3)),
                               atol=1e-6)
    np.testing.assert_allclose(path[1], -1.0 - 4.0 * (np.cos(psi) - np.cos(0.3)),
                               atol=1e-6)
