"""The adaptive inner loop on the Bullet Husky: held at a limit, features.

The Husky's turning efficiency, measured open loop (the physics guide),
lies between 0.14 and 0.62 whatever the command: the physical range the
learned one must stay in.
"""

import control as ct
import numpy as np
import pytest

pytest.importorskip("pybullet")

from mrac_control import twr  # noqa: E402
from mrac_control.twr.bullet import simulate_bullet  # noqa: E402
from mrac_control.twr.physics import husky  # noqa: E402
from mrac_control.twr.physics.bullet_world import BulletWorld  # noqa: E402
from mrac_control.twr.models.wheels import wheel_pair  # noqa: E402

#: The Husky's turning efficiency over headings and commands (open loop).
HUSKY_RANGE = (0.14, 0.62)


def _held_run(saturation, Ts=0.02):
    """4 s at a turn demand inside the limit, then 4 s of +-4 rad/s (limit 2).

    The outer law is a zero block, so the demand is the reference's
    velocities; the controller closes only the adaptive inner loop.
    """
    zero = ct.ss([], [], [], np.zeros((2, 3)), inputs=["x_e", "y_e", "psi_e"],
                 outputs=["u[0]", "u[1]"], name="zero")
    scenario = twr.paper_scenario().replace(
        limits=twr.CommandLimits(1.0, 2.0),
        inner_loop=twr.InnerLoop("adaptive", {"saturation": saturation}))
    controller = twr.TrackingController(twr.controller_blocks(zero, scenario),
                                        Ts)
    rows = []
    with BulletWorld(husky(), (0.0, 0.0, 0.0), Ts / 5) as world:
        R, b = world.geometry.wheel_radius, world.geometry.track_width
        for k in range(400):
            t = k * Ts
            state = world.state()
            r_b = 0.3 if t < 4.0 else (4.0 if int(t - 4.0) % 2 == 0 else -4.0)
            u_a, r_a = controller.step(t, state[:3], [0, 0, 0, 0.3, r_b],
                                       state[3:5])
            rows.append([t, r_a, state[4],
                         controller.last_signals["Lambda_r"]])
            world.drive(*wheel_pair(u_a, r_a, R, b))
            world.step(5)
    return np.array(rows).T


def test_learned_efficiency_stays_in_the_husky_range_at_the_limit():
    t, command, turned, learned = _held_run("conditional")
    held = t >= 4.0
    assert np.all(np.abs(command[held]) == pytest.approx(2.0))
    # before the limit: near the efficiency measured in the same samples
    measured = np.mean(turned[1:][(t[:-1] > 3.0) & ~held[:-1]]
                       / command[:-1][(t[:-1] > 3.0) & ~held[:-1]])
    assert learned[~held][-1] == pytest.approx(measured, rel=0.2)
    assert np.all((learned[held] >= HUSKY_RANGE[0])
                  & (learned[held] <= HUSKY_RANGE[1]))
    assert np.ptp(learned[held]) < 0.05 * learned[held][0]
    # adapting as if unclipped leaves the range under the same cycle
    _, _, _, swung = _held_run("learn")
    assert swung[held].min() < HUSKY_RANGE[0] or \
        swung[held].max() > HUSKY_RANGE[1]


def test_heading_features_run_on_the_husky():
    run = simulate_bullet("kanayama_i", twr.circle(radius=4.0, speed=0.8),
                          3.0, inner_loop=twr.InnerLoop("adaptive",
                                                        {"harmonics": 1}))
    labels = list(run.state_labels)
    weights = np.array([run.states[labels.index(f"inner_k_r_{s}1")][-1]
                        for s in ("cos", "sin")])
    assert np.all(np.isfinite(weights)) and np.any(weights != 0.0)
    learned = np.asarray(run.outputs["Lambda_r"], float)
    assert np.all((learned >= 0.05) & (learned <= 2.0))
