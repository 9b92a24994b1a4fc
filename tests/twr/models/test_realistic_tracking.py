"""MRAC tracking earth-fixed paths with the realistic robot A.

Robot: wheel radius 0.1 m, track 0.4 m, wheel speeds limited to
20 rad/s (2 m/s; the paths need at most ~13 rad/s, see
`check_feasibility`), velocity lag tau = 0.2 s, slip 0.9 on both
velocities, noise 2 cm / 2 cm / 0.01 rad at 10 Hz. Robot A starts
(0.5, -0.5) m and 0.3 rad off.
"""

import numpy as np
import pytest

from mrac_control import gain_trajectories
from mrac_control.twr.metrics import signal, tracking_error_stats
from mrac_control.twr import (RobotOptions, check_feasibility, figure_eight,
                              simulate, straight_line, trajectory_scenario,
                              waypoint_path)

POINTS = [(0, 0), (5, 0), (8, 3), (8, 8), (4, 10), (0, 7)]
TAU, KAPPA, SIGMA, LIMIT = 0.2, 0.9, 0.02, 20.0
ROBOT = RobotOptions(0.1, 0.4, max_wheel_speed=LIMIT, time_constant=TAU,
                     slip=KAPPA, noise_std=(SIGMA, SIGMA, SIGMA / 2))
OFFSET = (0.5, -0.5, 0.3)
SETTLE = 15.0  # s: end of the initial transient (the limit binds until ~7 s)


@pytest.mark.parametrize("path", [figure_eight(), waypoint_path(POINTS)],
                         ids=["figure_eight", "waypoints"])
def test_path_tracked_within_the_error_budget(path):
    """After the transient the true error stays inside a budget.

    The budget adds, to the error of the ideal kinematic robot on the
    same path (computed here), a first-order allowance for each effect:

    - lag: a first-order lag of tau delays the robot by about tau, i.e.
      at most tau * u_max along the path;
    - slip: the ground sees kappa times the command; the feedback must
      make up (1 - kappa) / kappa of the reference velocities. Along
      track K1[0,0] >= K1[0,0](0) = 1 (its rate 5 x_e^2 is >= 0), so the
      steady error is at most (1 - kappa) / kappa * u_max; across track
      we allow the same with r_max (gain K1[1,1] ~ 1 per m);
    - noise: 3 sigma of the position noise;
    - saturation: none, the path is feasible with headroom (checked),
      so the limit binds only in the transient.
    """
    assert check_feasibility(path, robot=ROBOT).feasible
    ideal = simulate(trajectory_scenario(path, offset=OFFSET,
                                         output_spacing=0.02))
    real = simulate(trajectory_scenario(path, offset=OFFSET, robot=ROBOT,
                                        output_spacing=0.02))
    t = np.linspace(0.0, path.duration, 3001)
    u_max, r_max = path.u_b(t).max(), np.abs(path.r_b(t)).max()
    budget = (tracking_error_stats(ideal, SETTLE)["max"] + TAU * u_max
              + (1 - KAPPA) / KAPPA * (u_max + r_max) + 3 * SIGMA)
    stats = tracking_error_stats(real, SETTLE)
    assert stats["max"] < budget
    assert stats["rms"] < 0.5 * budget
    # the effects were really on: the wheel limit binds at the start,
    # never passed, and the measured posture is not the true one
    w = np.vstack([signal(real, "w_R"), signal(real, "w_L")])
    assert np.all(np.abs(w) <= LIMIT)
    assert np.any(np.isclose(np.abs(w), LIMIT))
    assert np.std(signal(real, "x_a") - signal(real, "x_a_true")) > SIGMA / 2
    assert stats["max"] > tracking_error_stats(ideal, SETTLE)["max"]


def test_slip_is_made_up_by_the_along_track_error():
    # Straight line at u_b = 1 m/s, slip 0.8 on u only, no offset. In
    # quasi-steady state y_e = psi_e = 0 and the ground speed matches:
    # 0.8 (u_b + K1[0,0] x_e) = u_b, so x_e * K1[0,0] = u_b (1 - k) / k
    # = 0.25 m/s. K1[0,0] keeps growing (rate 5 x_e^2), so x_e -> 0 like
    # under integral action, but their product stays put.
    scenario = trajectory_scenario(straight_line(speed=1.0, duration=30.0),
                                   robot=RobotOptions(slip=(0.8, 1.0)),
                                   output_spacing=0.05)
    resp = simulate(scenario)
    K1, _ = gain_trajectories(resp)
    late = resp.time >= 15.0
    product = signal(resp, "x_e")[late] * K1[0, 0, late]
    np.testing.assert_allclose(product, 0.25, rtol=0.03)
    assert np.all(np.diff(K1[0, 0]) >= -1e-9)  # K1[0,0] never decreases
    assert signal(resp, "x_e")[-1] < signal(resp, "x_e")[late][0]
