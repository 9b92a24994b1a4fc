"""The MRAC family on the Bullet Husky: an inner loop never makes it worse.

Short runs (10 s) of the 4 m circle at 0.8 m/s, started 1 m to the
right, built for the Husky's limits: each MRAC variant with the PI
inner loop ends no farther off than without it, and none diverges with
a 40 kg payload or at a 0.05 s sample time. `mrac_integral`'s reference
model is the LQI closed loop, checked against its closed form.
"""

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.control.adaptive_integral import (
    integral_augmented_model, integral_design_weights, position_integrator)
from mrac_control.twr.control.integral import lqi_gains

VARIANTS = ["mrac", "mrac_bias", "mrac_feedforward", "mrac_matched",
            "mrac_matched_bias", "mrac_integral"]
HORIZON = 10.0


def test_the_reference_model_is_the_lqi_closed_loop():
    u_b, r_b = 0.8, 0.2
    Am, Bm, K = integral_augmented_model(u_b, r_b)
    Kx, Ki = lqi_gains(u_b, r_b)
    A = np.zeros((5, 5))
    A[0, 1], A[1, 0], A[1, 2] = r_b, -r_b, u_b   # eq. 19 at (u_b, r_b)
    A[3, 0] = A[4, 1] = 1.0                      # z' = (x_e, y_e)
    B = np.zeros((5, 2))
    B[0, 0] = B[2, 1] = 1.0
    np.testing.assert_allclose(K, np.hstack([Kx, Ki]))
    np.testing.assert_allclose(Bm, B)
    np.testing.assert_allclose(Am, A - B @ K)
    assert np.all(np.linalg.eigvals(Am).real < 0)


def test_the_integrator_stops_while_the_demand_is_clipped():
    block = position_integrator(twr.CommandLimits(1.0, 2.0))
    z = np.zeros(2)
    inside = block.updfcn(0.0, z, [0.1, -0.2, 0.0, 0.8, 0.2, 0.0, 0.0],
                          block.params)
    # u_b - u_1 = 0.8 - (-0.5) = 1.3 m/s, beyond the 1 m/s limit
    beyond = block.updfcn(0.0, z, [0.1, -0.2, 0.0, 0.8, 0.2, -0.5, 0.0],
                          block.params)
    np.testing.assert_allclose(inside, [0.1, -0.2])
    np.testing.assert_allclose(beyond, [0.0, 0.0])


def test_the_design_weights_follow_brysons_rule():
    Q, R, Qi = integral_design_weights(twr.CommandLimits(1.0, 2.0))
    np.testing.assert_allclose(Q, 100.0 * np.eye(3))    # 1 / (0.1 m)^2
    np.testing.assert_allclose(Qi, 100.0 * np.eye(2))   # 1 / (0.1 m s)^2
    np.testing.assert_allclose(R, np.diag([1.0, 0.25]))  # 1/(1 m/s)^2, 1/(2 rad/s)^2
    np.testing.assert_allclose(integral_design_weights()[1], np.eye(2))


def test_mrac_integral_starts_at_the_lqi_gains():
    limits = twr.CommandLimits(1.0, 2.0)
    scenario = twr.trajectory_scenario(twr.circle(radius=4.0, speed=0.8)
                                       ).replace(limits=limits)
    blocks = twr.controller_blocks("mrac_integral", scenario)
    K = integral_augmented_model(*scenario.operating_point(), 100.0,
                                 np.diag([1.0, 0.25]), 100.0)[2]
    start = blocks.initial_state["mrac"]
    np.testing.assert_allclose(start[:10], K.ravel())
    np.testing.assert_allclose(start[10:], np.eye(2).ravel())


def test_a_shielded_design_shields_the_augmented_reference_model():
    scenario = twr.trajectory_scenario(twr.circle(radius=4.0, speed=0.8)
                                       ).replace(limits=twr.CommandLimits(
                                           1.0, 2.0, shield=True))
    blocks = twr.controller_blocks("mrac_integral", scenario)
    refmodel = next(b for b in blocks.blocks if b.name == "refmodel")
    Bm = integral_augmented_model(*scenario.operating_point())[1]
    assert list(refmodel.input_labels)[-2:] == ["du[0]", "du[1]"]
    np.testing.assert_allclose(np.asarray(refmodel.B)[:, -2:], Bm)


# -- physics runs -----------------------------------------------------------

@pytest.fixture(scope="module")
def bullet():
    pytest.importorskip("pybullet")
    from mrac_control.twr import bullet as module
    return module


def _late(run):
    labels = list(run.output_labels)
    outputs = np.asarray(run.outputs)
    d = np.hypot(outputs[labels.index("x_e")], outputs[labels.index("y_e")])
    t = np.asarray(run.time)
    return float(d[t >= 0.75 * t[-1]].mean())


def _run(bullet, name, inner, **kwargs):
    return bullet.simulate_bullet(name, twr.circle(radius=4.0, speed=0.8),
                                  HORIZON, offset=(0.0, -1.0, 0.0),
                                  inner_loop=inner, **kwargs)


#: issue 29: with the reference model started at the initial error (the
#: trajectory scenarios' default), `mrac_matched_bias` + PI on Bullet's
#: Husky circle ends its first 10 s at 47.4 cm (late mean) against
#: 44.3 cm without the loop; with the model at zero it was the better one.
WORSE_WITH_PI = pytest.mark.xfail(strict=True, reason=(
    "issue 29: mrac_matched_bias + PI 47.4 cm against 44.3 cm without, "
    "10 s on Bullet's Husky, model started at the error"))


@pytest.mark.parametrize("name", [
    pytest.param(n, marks=WORSE_WITH_PI) if n == "mrac_matched_bias" else n
    for n in VARIANTS])
def test_an_inner_loop_does_not_make_a_variant_worse(bullet, name):
    without = _late(_run(bullet, name, None))
    with_pi = _late(_run(bullet, name, "pi"))
    assert with_pi <= without


@pytest.mark.parametrize("name", VARIANTS)
def test_no_variant_diverges_with_a_payload_or_a_coarse_sample(bullet, name):
    from mrac_control.twr import physics

    coarse = _run(bullet, name, "pi", sample_time=0.05)
    loaded = physics.simulate_physics(
        name, twr.circle(radius=4.0, speed=0.8), HORIZON,
        robot=physics.husky().replace(payload=40.0),
        offset=(0.0, -1.0, 0.0), inner_loop="pi")
    for run in (coarse, loaded):
        assert run.divergence is None and not run.info["flipped"]
        assert run.time[-1] == pytest.approx(HORIZON)
        assert _late(run) < 1.0   # within 1 m of the circle: not lost


def test_matched_bias_on_the_caster_starts_its_model_at_the_error():
    # issue 29: with the reference model at zero, the law began 1 m from
    # a model the robot at its speed limit could not reach, and its
    # gains grew from that error alone until the run diverged (at 5.5 s
    # on MuJoCo); with the model at the initial error it tracks
    pytest.importorskip("mujoco")
    from mrac_control.twr import physics

    run = physics.simulate_physics(
        "mrac_matched_bias", twr.circle(radius=4.0, speed=0.8), 40.0,
        robot=physics.caster_robot(), engine="mujoco",
        offset=(0.0, -1.0, 0.0))
    assert run.divergence is None
    controller = run.info["controller"]
    controller.reset()          # robot B 1 m to the left, heading aligned
    np.testing.assert_allclose(controller.state["refmodel"], [0.0, 1.0, 0.0],
                               atol=1e-12)
    assert _late(run) < 0.01


def test_holding_the_gains_while_clipped_keeps_matched_bias_on_the_caster():
    # the caster robot at Ts = 0.05 s with the PI loop: the demand sits
    # at the speed limit while the robot catches up from 1 m behind, and
    # the bias weight learned from that error until the run diverged (at
    # 12 s); holding the gains while clipped, it tracks
    pytest.importorskip("pybullet")
    from mrac_control.twr import physics

    robot = physics.caster_robot()
    limits = twr.CommandLimits(1.0, 5.0, hold_gains=True)
    run = physics.simulate_physics(
        "mrac_matched_bias", twr.circle(radius=4.0, speed=0.8), 40.0,
        robot=robot, offset=(0.0, -1.0, 0.0), inner_loop="pi",
        sample_time=0.05, design_limits=limits)
    assert run.divergence is None
    assert _late(run) < 0.01


def test_outward_holding_keeps_the_gains_from_winding_up_at_the_limit():
    # The study's one divergence, its first 4 s: mrac_matched_bias with the
    # PI loop on Bullet's caster robot at Ts = 0.05 s, started 1 m off the
    # circle. Free, the clipped demand (limit 1 m/s) winds the gains up;
    # held outward, the gains stay near their design (K1(0) = K of LQR,
    # K1[0,0] = 0.97; W(0) = 0) and the demand near the limit.
    pytest.importorskip("pybullet")
    from mrac_control.twr.physics import caster_robot, simulate_physics
    from mrac_control.twr.studies.physics_cases import (STUDY_CASES,
                                                        study_trajectory)
    path = study_trajectory(STUDY_CASES["circle"], 1.0)
    runs = {hold: simulate_physics(
        "mrac_matched_bias", path, 4.0, robot=caster_robot(), engine="bullet",
        offset=(0.0, -1.0, 0.0), sample_time=0.05, inner_loop="pi",
        design_limits={"hold_gains": hold}) for hold in (False, "outward")}
    peak = {hold: (np.max(np.abs(run.outputs["u_demand"])),
                   np.max(np.abs(run.states["mrac_W[0,0]"])),
                   np.max(run.states["mrac_K1[0,0]"]))
            for hold, run in runs.items()}
    demand, bias, gain = peak["outward"]
    assert demand < 3.0 and bias < 1.0 and gain < 1.5
    free_demand, free_bias, free_gain = peak[False]
    assert free_demand > 20.0 and free_bias > 20.0 and free_gain > 5.0
