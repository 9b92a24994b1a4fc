"""The caster robot's turn-limit cycle (issue 29, item 4), on short runs.

The shipped caster robot turns at about 0.95 of its command but reaches
a commanded turn only at its yaw acceleration (about 13 rad/s^2 on
Bullet, torque and grip limited): 0.4 s to its 5 rad/s limit. On the
circle of radius 4 m at 0.8 m/s the reference turns at 0.8 / 4 = 0.2
rad/s, 4 % of that limit, so a robot that tracks never needs the limit
once the start transient is over. A loop too fast for that acceleration
is stable near the path but, once a large start error saturates the
robot, falls into a cycle with its command swinging between the turn
limits. These tests read the fraction of the last half of a 10 s run
with the command at the turn limit: 0 for a tracking loop, near 1 in
the cycle.
"""

import numpy as np
import pytest

pytest.importorskip("pybullet")

from mrac_control import twr  # noqa: E402
from mrac_control.twr.physics import caster_robot, simulate_physics  # noqa

CIRCLE = twr.circle(radius=4.0, speed=0.8)
TURN_LIMIT = 5.0  # 10 rad/s wheels x 0.1 m / (0.4 m / 2)


def late_at_turn_limit(controller, offset, inner_loop=None):
    run = simulate_physics(controller, CIRCLE, 10.0, robot=caster_robot(),
                           offset=offset, inner_loop=inner_loop)
    r_a = np.asarray(run.outputs["r_a"])
    late = r_a[len(r_a) // 2:]
    return float(np.mean(np.abs(late) >= 0.99 * TURN_LIMIT))


@pytest.mark.parametrize("controller", ["kanayama", "kanayama_i"])
def test_kanayama_leaves_the_turn_limit_from_1m(controller):
    assert late_at_turn_limit(controller, (0.0, -1.0, 0.0)) == 0.0


def test_mrac_integral_tracks_near_the_path():
    # locally stable: from 2 cm the robot never needs the limit
    assert late_at_turn_limit("mrac_integral", (0.0, -0.02, 0.0)) < 0.05


@pytest.mark.parametrize("inner_loop", [None, "pi", "adaptive"])
def test_mrac_integral_leaves_the_turn_limit_from_1m(inner_loop):
    assert late_at_turn_limit("mrac_integral", (0.0, -1.0, 0.0),
                              inner_loop) < 0.05


@pytest.mark.xfail(strict=True, reason="issue 29: Kanayama's fixed gains "
                   "(Ky v = 51 rad/s per m at 0.8 m/s) cycle on the caster "
                   "from 2 m even without an inner loop; the PI loop's "
                   "Husky-fitted gains bring the cycle in from 1 m")
def test_kanayama_i_with_pi_leaves_the_turn_limit_from_1m():
    assert late_at_turn_limit("kanayama_i", (0.0, -1.0, 0.0), "pi") < 0.05


def test_mrac_integral_with_adaptive_leaves_the_turn_limit_from_paper_start():
    # the loop's lag and rates follow the drive's bandwidth, and it adapts
    # only once robot and model have settled: from the paper's start the
    # start transient at the limit no longer drives its gain into a cycle
    assert late_at_turn_limit("mrac_integral", (0.2, 1.0, np.pi / 2),
                              "adaptive") < 0.05
