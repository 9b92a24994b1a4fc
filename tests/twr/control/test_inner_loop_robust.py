"""The adaptive inner loop under a limit cycle, and its heading features.

Every expected number is derived here: by hand from the law, or from a
robot whose efficiency is known by construction (a realistic robot's
slip, a test-only plant whose efficiency is a given function of the
heading), or measured on the physics robot independently of the loop.
"""

import control as ct
import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.control.inner_loop import (InnerLoop, adaptive_loop_output,
                                                 adaptive_loop_update,
                                                 velocity_adaptive_loop,
                                                 velocity_pi_loop)
from mrac_control.twr.models.limits import CommandLimits
from mrac_control.twr.models.robot import realistic_robot

TURN_LIMITED = CommandLimits(speed=3.0, turn_rate=1.0)


def _theta(loop):
    return loop.outfcn.kernel.pack(loop.params, 1.0)


def _rates(x, u, **options):
    loop = velocity_adaptive_loop(limits=TURN_LIMITED, **options)
    dx = np.empty(len(x))
    adaptive_loop_update(0.0, np.asarray(x, float), np.asarray(u, float),
                         _theta(loop), dx)
    return dx


# k_r = 2 and r_d = 0.8: the turn command 1.6 is clipped to 1, which
# realises the demand 1 / 2 = 0.5; the speed command 0.6 is not clipped.
# The reference model (0.5, 0.45) is within 0.1 of each limit of its
# demand and the filtered velocities (0.55, 0.7) equal the measured
# ones: settled, so the unclipped law adapts at its full rate.
X = [0.5, 0.45, 1.0, 2.0, 0.55, 0.7]


def test_a_clipped_gain_may_only_fall_on_the_error_to_the_realised_demand():
    # the robot turns at 0.7 > 0.5: the gain falls at -200 (0.7 - 0.5) 0.5
    dx = _rates(X, [0.6, 0.8, 0.55, 0.7])
    np.testing.assert_allclose(dx, [10.0 * (0.6 - 0.5), 10.0 * (0.5 - 0.45),
                                    -20.0 * (0.55 - 0.5) * 0.6, -20.0,
                                    0.0, 0.0])
    # at 0.3 < 0.5 it would grow (the command further out): held
    assert _rates(X, [0.6, 0.8, 0.55, 0.3])[3] == 0.0


def test_the_other_rules_under_a_limit():
    u = [0.6, 0.8, 0.55, 0.3]
    settled = X[:5] + [0.3]
    # 'learn': the MRAC gradient on the reference model's error, 0.3 - 0.45
    assert _rates(settled, u, saturation="learn")[3] == pytest.approx(
        -200.0 * (0.3 - 0.45) * 0.5)
    assert _rates(X, [0.6, 0.8, 0.55, 0.7], saturation="freeze")[3] == 0.0
    with pytest.raises(ValueError, match="saturation"):
        velocity_adaptive_loop(saturation="hold")


def test_the_law_adapts_once_model_and_robot_have_settled():
    # the turn limit is 1, so 'settled' is within 0.1: a reference model
    # 0.15 from its demand half-way out (weight 2 - 0.15 / 0.1 = 0.5),
    # 0.2 or more out of it, or a measured velocity 0.25 from its
    # filtered value (still accelerating), stops adaptation
    u = [0.6, 0.2, 0.55, 0.3]
    rate = _rates([0.5, 0.05, 1.0, 2.0, 0.55, 0.3], u)
    assert rate[3] == pytest.approx(0.5 * -200.0 * (0.3 - 0.05) * 0.2)
    assert _rates([0.5, 0.0, 1.0, 2.0, 0.55, 0.3], u)[3] == 0.0
    assert _rates([0.5, 0.2, 1.0, 2.0, 0.55, 0.05], u)[3] == 0.0
    # without limits there is no scale to call settled: no gate
    loop = velocity_adaptive_loop()
    dx = np.empty(6)
    adaptive_loop_update(0.0, np.array([0.5, 0.0, 1.0, 2.0, 0.55, 0.05]),
                         np.array(u), _theta(loop), dx)
    assert dx[3] == pytest.approx(-200.0 * (0.3 - 0.0) * 0.2)


def test_leakage_and_dead_zone_by_hand():
    u = [0.6, 0.2, 0.55, 0.3]                      # nothing clipped
    x = [0.5, 0.2, 1.0, 2.0, 0.55, 0.3]            # settled
    dx = _rates(x, u, leakage=0.5)
    np.testing.assert_allclose(dx[2:4], [-20.0 * 0.05 * 0.6 - 0.5 * 0.0,
                                         -200.0 * 0.1 * 0.2 - 0.5 * 1.0])
    dx = _rates(x, u, dead_zone=0.08)              # |e_u| = 0.05 inside
    np.testing.assert_allclose(dx[2:4], [0.0, -200.0 * 0.1 * 0.2])
    with pytest.raises(ValueError, match="leakage"):
        velocity_adaptive_loop(leakage=-1.0)


def test_heading_features_by_hand():
    loop = velocity_adaptive_loop(harmonics=1, rate_feature=True)
    assert loop.input_labels[-1] == "psi_a"
    assert loop.state_labels[3:] == ["k_r", "k_r_cos1", "k_r_sin1",
                                     "k_r_rate", "u_f", "r_f"]
    psi, r_d = 0.3, 0.5
    phi = np.array([1.0, np.cos(4 * psi), np.sin(4 * psi), r_d])
    weights = np.array([1.5, 0.4, -0.2, 0.6])
    x = np.concatenate([[0.5, 0.1, 1.0], weights, [0.55, 0.3]])
    u = np.array([0.6, r_d, 0.55, 0.3, psi + 2 * np.pi])  # wrapped or not
    k_r = weights @ phi
    y = loop.output(0.0, x, u)
    np.testing.assert_allclose(y[[1, 3]], [k_r * r_d, 1.0 / k_r])
    dx = loop.dynamics(0.0, x, u)
    np.testing.assert_allclose(dx[3:-2], -200.0 * (0.3 - 0.1) * r_d * phi)
    assert InnerLoop("adaptive", {"harmonics": 1}).initial_state().tolist() \
        == [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0]


def _square_demand(t, hold):
    """r_d 0.4 until `hold`, then +-3 (beyond the limit 1) each second."""
    flips = np.floor(t - hold) % 2 == 0
    r = np.where(t < hold, 0.4, np.where(flips, 3.0, -3.0))
    return np.vstack([0.5 * np.ones_like(t), r])


@pytest.mark.parametrize("saturation, stays", [("conditional", True),
                                               ("learn", False)])
def test_limit_cycle_on_a_robot_slower_than_the_model(saturation, stays):
    # the robot turns at 0.5 of the command (slip, by construction), with
    # a 0.5 s lag on the turn channel where the loop's model has 0.1 s:
    # 4 s of a demand inside the limit, then 4 s of bang-bang at it
    options = twr.RobotOptions(slip=(1.0, 0.5), time_constant=(0.1, 0.5))
    loop = velocity_adaptive_loop(limits=CommandLimits(1.0, 1.0),
                                  saturation=saturation)
    system = ct.interconnect([loop, realistic_robot(options)],
                             inputs=["u_d", "r_d"],
                             outputs=["r_a", "Lambda_r"])
    t = np.arange(0.0, 8.0, 0.005)
    x0 = np.concatenate([InnerLoop("adaptive").initial_state(),
                         options.initial_state([0.0, 0.0, 0.0])])
    run = ct.input_output_response(system, t, _square_demand(t, 4.0), x0,
                                   solve_ivp_kwargs={"max_step": 0.005})
    command, learned = run.outputs
    held = t >= 4.0
    assert np.all(np.abs(command[held]) == pytest.approx(1.0))
    assert learned[~held][-1] == pytest.approx(0.5, rel=0.02)
    inside = np.abs(learned[held] - 0.5) <= 0.05 * 0.5
    assert bool(np.all(inside)) == stays
    if not stays:   # the defect: the estimate collapses toward its bound
        assert learned[held].min() < 0.25


def test_sampled_law_holds_at_the_limit():
    # Euler law at Ts = 0.01 s on the exact ZOH of the same slow robot
    loop = velocity_adaptive_loop(limits=CommandLimits(1.0, 1.0))
    theta, Ts, tau, efficiency = _theta(loop), 0.01, 0.5, 0.5
    x, r, y, dx = InnerLoop("adaptive").initial_state(), 0.0, np.empty(4), \
        np.empty(6)
    learned = []
    for k in range(900):
        u_d, r_d = _square_demand(np.array([k * Ts]), 5.0)[:, 0]
        u = np.array([u_d, r_d, u_d, r])   # the speed channel ideal
        adaptive_loop_output(0.0, x, u, theta, y)
        adaptive_loop_update(0.0, x, u, theta, dx)
        x = x + Ts * dx
        r = efficiency * y[1] + (r - efficiency * y[1]) * np.exp(-Ts / tau)
        learned.append(y[3])
    learned = np.array(learned)
    assert learned[499] == pytest.approx(0.5, rel=0.05)
    np.testing.assert_allclose(learned[500:], 0.5, rtol=0.05)


def _heading_plant_run(harmonics, horizon=30.0, dt=0.002):
    """Euler run of a test-only plant with efficiency 1 / (1.5 + 0.5 cos 4 psi).

    Its lag is the loop's (10 1/s) and the ideal gain 1.5 + 0.5 cos 4 psi
    is in the span of one harmonic: the weights (1.5, 0.5, 0).
    """
    loop = velocity_adaptive_loop(gamma=(20.0, 20.0), harmonics=harmonics)
    theta = _theta(loop)
    x = InnerLoop("adaptive", {"harmonics": harmonics}).initial_state()
    psi, r, y, dx = 0.0, 0.0, np.empty(4), np.empty(len(x))
    errors = []
    for k in range(int(horizon / dt)):
        true = 1.0 / (1.5 + 0.5 * np.cos(4.0 * psi))
        u = np.array([0.5, 0.8, 0.5, r, psi][:4 + (harmonics > 0)])
        adaptive_loop_output(0.0, x, u, theta, y)
        adaptive_loop_update(0.0, x, u, theta, dx)
        errors.append(abs(y[3] - true) / true)
        x = x + dt * dx
        r += dt * 10.0 * (true * y[1] - r)
        psi += dt * r
    return x, np.array(errors)


def test_heading_features_learn_a_heading_dependent_efficiency():
    x, errors = _heading_plant_run(1)
    np.testing.assert_allclose(x[3:6], [1.5, 0.5, 0.0], atol=0.03)
    late = errors[-len(errors) // 4:]
    assert late.max() < 0.01
    _, plain = _heading_plant_run(0)
    # one gain at the same rate lags the +-33 % swing of the ideal gain
    assert plain[-len(plain) // 4:].max() > 0.1


def test_features_learn_a_constant_efficiency_sampled():
    robot = twr.RobotOptions(slip=(1.0, 0.4), time_constant=0.1)
    scenario = twr.paper_scenario().replace(
        robot=robot, limits=CommandLimits(3.0, 2.0),
        inner_loop=InnerLoop("adaptive", {"harmonics": 1}))
    run = twr.simulate(scenario, horizon=20.0, sample_time=0.01)
    learned = np.asarray(run.outputs["Lambda_r"], float)
    assert learned[-1] == pytest.approx(0.4, rel=0.03)


def test_the_drive_bandwidth_caps_the_default_gains():
    from mrac_control.twr.control.inner_adaptive import adaptive_rates
    from mrac_control.twr.control.inner_loop import pi_integral_gains

    # a drive that reaches 1 m/s in 0.15 s: omega = 6.67 1/s; the PI
    # integral pole ki / (1 + kp) at omega / 2: ki = 1.5 * 3.33, 2 * 3.33
    slow = CommandLimits(1.0, 5.0, acceleration=20.0 / 3.0)
    np.testing.assert_allclose(pi_integral_gains((0.5, 1.0), slow),
                               [5.0, 20.0 / 3.0])
    # 22.5 1/s (the Husky's motors) or unknown: the defaults (10, 20)
    for limits in (CommandLimits(1.0, 2.0, acceleration=22.5),
                   CommandLimits(1.0, 2.0), None):
        np.testing.assert_allclose(pi_integral_gains((0.5, 1.0), limits),
                                   [10.0, 20.0])
    a, gamma = adaptive_rates(slow)
    assert a == pytest.approx(20.0 / 3.0)
    np.testing.assert_allclose(gamma, np.array([20.0, 200.0]) * a / 10.0)
    assert adaptive_rates(None)[0] == 10.0
    loop = velocity_adaptive_loop(limits=slow)
    assert loop.params["inner_bandwidth"] == pytest.approx(20.0 / 3.0)
    assert velocity_pi_loop(limits=slow).params["inner_ki"][1] == \
        pytest.approx(20.0 / 3.0)


def test_physics_runs_give_the_adaptive_loop_its_robots_drive():
    from mrac_control.twr.physics.detect import DriveGeometry
    from mrac_control.twr.physics.run import physics_inner_loop

    def drive(wheelbase):
        return DriveGeometry(0.1, 0.4, wheelbase, ("l",), ("r",), (1.0, 1.0),
                             1.0, 5.0, 2.0)

    caster, skid = drive(0.0), drive(0.5)
    assert physics_inner_loop("adaptive", caster).options == {"drive": "servo"}
    assert physics_inner_loop("adaptive", skid).options == {"drive": "lag"}
    kept = InnerLoop("adaptive", {"drive": "lag", "gamma": (1.0, 2.0)})
    assert physics_inner_loop(kept, caster) is kept
    assert physics_inner_loop(InnerLoop("adaptive", {"harmonics": 1}), caster
                            ).options == {"harmonics": 1, "drive": "servo"}
    assert physics_inner_loop("pi", caster) == InnerLoop("pi")
    assert physics_inner_loop(None, caster) is None
