"""Command limits as a design input, and inner velocity loops."""

import control as ct
import numpy as np
import pytest
from scipy.linalg import expm

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.control.inner_loop import (InnerLoop, adaptive_loop_update,
                                         velocity_adaptive_loop,
                                         velocity_pi_loop)
from mrac_control.twr.control.integral import (kanayama_i_law, kanayama_i_update,
                                       lqi_law, lqi_update)
from mrac_control.twr.models.limits import (CommandLimits, limited_command,
                                     shield_reference_model)
from mrac_control.twr.models.posture import twr_input_matrix

LIMITS = CommandLimits(speed=3.0, turn_rate=2.0)
#: A robot that turns at 40 % of the commanded rate, with a 0.1 s lag.
SKID = twr.RobotOptions(slip=(1.0, 0.4), time_constant=0.1)


def _out(response, name):
    return np.asarray(response.outputs[name], float)


@pytest.mark.parametrize("field, value", [("speed", 0.0), ("speed", -1.0),
                                          ("turn_rate", np.nan),
                                          ("turn_rate", np.inf)])
def test_limits_must_be_positive_and_finite(field, value):
    kwargs = {"speed": 1.0, "turn_rate": 1.0, field: value}
    with pytest.raises(ValueError, match=field):
        CommandLimits(**kwargs)


def test_scenario_refuses_limits_of_another_type():
    with pytest.raises(TypeError, match="limits"):
        twr.paper_scenario().replace(limits=(1.0, 2.0))


def test_unknown_inner_loop_is_refused_by_name():
    with pytest.raises(ValueError, match="inner_loop"):
        twr.paper_scenario().replace(inner_loop="pid")
    with pytest.raises(ValueError, match="kp"):
        InnerLoop("adaptive", {"kp": (1.0, 1.0)})


def test_limited_command_clips_and_reports_the_deficit():
    block = limited_command(LIMITS)
    # u_b - u_1 = 2 - (-1.5) = 3.5 -> 3.0; r_b - u_2 = 0.5 - 3 = -2.5 -> -2
    y = block.output(0.0, [], [2.0, 0.5, -1.5, 3.0])
    np.testing.assert_allclose(y, [3.0, -2.0, 0.5, -0.5])
    y = block.output(0.0, [], [2.0, 0.5, 0.5, 0.25])
    np.testing.assert_allclose(y, [1.5, 0.25, 0.0, 0.0])


def test_shielded_reference_model_adds_b_du():
    refmodel = ct.ss(np.diag([-10.0, -2.0, -50.0]), np.eye(3), np.eye(3), 0,
                     name="refmodel", inputs=[f"r[{i}]" for i in range(3)],
                     states=[f"xm[{i}]" for i in range(3)],
                     outputs=[f"xm[{i}]" for i in range(3)])
    shielded = shield_reference_model(refmodel)
    np.testing.assert_array_equal(shielded.B[:, 3:], twr_input_matrix())
    np.testing.assert_array_equal(shielded.B[:, :3], np.eye(3))
    assert list(shielded.input_labels)[3:] == ["du[0]", "du[1]"]


@pytest.mark.parametrize("controller", ["mrac", "lqr", "place", "kanayama",
                                        "lqi", "kanayama_i", "mrac_bias",
                                        "mrac_matched"])
def test_commands_respect_the_limits(controller):
    scenario = twr.paper_scenario().replace(limits=LIMITS)
    for sample_time in (None, 0.01):
        response = twr.simulate(scenario, horizon=3.0, controller=controller,
                                sample_time=sample_time,
                                guards=mc.Guards(on_divergence="flag"))
        assert np.max(np.abs(_out(response, "u_a"))) <= 3.0 + 1e-12
        assert np.max(np.abs(_out(response, "r_a"))) <= 2.0 + 1e-12
    # Kanayama asks for 402 rad/s at first: the limit binds
    if controller == "kanayama":
        assert np.max(np.abs(_out(response, "r_a"))) == pytest.approx(2.0)


def test_integrators_stop_exactly_while_clipped():
    law = kanayama_i_law(limits=LIMITS)
    theta = law.outfcn.kernel.pack(law.params, 1.0)
    dz = np.empty(2)
    # x_e = 5 m: Kanayama asks u_a = u_b cos(0) + Kx x_e, far beyond 3 m/s
    kanayama_i_update(0.0, np.zeros(2), np.array([5.0, 0.1, 0.0, 2.0, 0.0]),
                      theta, dz)
    np.testing.assert_array_equal(dz, [0.0, 0.0])
    # u_a = 2 + 10 * 0.01 = 2.1, r_a = 2 * 64 * 0.005 = 0.64: within
    kanayama_i_update(0.0, np.zeros(2),
                      np.array([0.01, 0.005, 0.0, 2.0, 0.0]), theta, dz)
    np.testing.assert_array_equal(dz, [0.01, 0.005])
    law = lqi_law(2.0, 0.5, limits=LIMITS)
    theta = law.outfcn.kernel.pack(law.params, 1.0)
    lqi_update(0.0, np.zeros(2), np.array([5.0, 0.1, 0.0, 2.0, 0.5]), theta,
               dz)
    np.testing.assert_array_equal(dz, [0.0, 0.0])


def test_kanayama_i_integrals_stay_bounded_under_clipping():
    # Without the gate the integrals wind up while the robot is clipped
    # (the Husky lost the robot: 5.6 m); with it they stay small.
    scenario = twr.paper_scenario().replace(limits=CommandLimits(2.2, 0.8))
    response = twr.simulate(scenario, horizon=20.0, controller="kanayama_i",
                            sample_time=0.01)
    z = np.asarray(response.states[[i for i, s in
                                    enumerate(response.state_labels)
                                    if "kanayama_i" in s]], float)
    assert np.max(np.abs(z)) < 1.0
    late = response.time > 15.0
    assert np.max(np.hypot(_out(response, "x_e"),
                           _out(response, "y_e"))[late]) < 1e-3


def test_pi_loop_matches_the_closed_form_on_a_lagging_plant():
    kp, ki, kappa, tau, d = 0.5, 4.0, 0.4, 0.1, 0.3
    pi = velocity_pi_loop(kp=(kp, kp), ki=(ki, ki))
    plant = ct.ss(-np.eye(2) / tau, kappa * np.eye(2) / tau, np.eye(2), 0,
                  name="plant", inputs=["u_a", "r_a"],
                  outputs=["u_a_true", "r_a_true"], states=["zu", "zr"])
    loop = ct.interconnect([pi, plant], inputs=["u_d", "r_d"],
                           outputs=["u_a_true", "r_a_true"])
    t = np.linspace(0.0, 2.0, 201)
    response = ct.input_output_response(loop, t, np.vstack([np.full_like(t, d),
                                                            np.zeros_like(t)]),
                                        np.zeros(4),
                                        solve_ivp_kwargs={"rtol": 1e-10,
                                                          "atol": 1e-12})
    # one channel, x = (z, z_i): tau z' = kappa (d + kp (d - z) + ki z_i) - z
    A = np.array([[-(1 + kappa * kp) / tau, kappa * ki / tau], [-1.0, 0.0]])
    b = np.array([kappa * (1 + kp) * d / tau, d])
    steady = np.linalg.solve(A, -b)
    expected = [steady[0] + (expm(A * s) @ (-steady))[0] for s in t]
    np.testing.assert_allclose(response.outputs[0], expected, atol=1e-7)
    assert steady[0] == pytest.approx(d, rel=1e-12)  # integral action


@pytest.mark.parametrize("sample_time", [None, 0.01])
def test_adaptive_loop_learns_the_turning_efficiency(sample_time):
    scenario = twr.paper_scenario().replace(robot=SKID, limits=LIMITS,
                                            inner_loop="adaptive")
    response = twr.simulate(scenario, horizon=20.0, sample_time=sample_time)
    # continuous: the gradient law's fixed point k = 1 / Lambda exactly;
    # sampled (Euler law, ZOH plant at Ts = 0.01 s = tau / 10): 1 %
    tolerance = 1e-3 if sample_time is None else 2e-2
    assert _out(response, "Lambda_r")[-1] == pytest.approx(0.4,
                                                           rel=tolerance)
    assert _out(response, "Lambda_u")[-1] == pytest.approx(1.0,
                                                           rel=tolerance)


def test_adaptive_law_rate_is_the_mrac_gradient():
    loop = velocity_adaptive_loop(bandwidth=10.0, gamma=(20.0, 200.0))
    theta = loop.outfcn.kernel.pack(loop.params, 1.0)
    x = np.array([0.5, 0.1, 1.0, 2.0])
    u = np.array([0.6, 0.2, 0.55, 0.3])  # demand, then measured velocities
    x = np.concatenate([x, [0.4, 0.2]])  # the measured ones filtered
    dx = np.empty(6)
    adaptive_loop_update(0.0, x, u, theta, dx)
    np.testing.assert_allclose(dx[:2], 10.0 * (u[:2] - x[:2]))
    np.testing.assert_allclose(dx[2:4], [-20.0 * (0.55 - 0.5) * 0.6,
                                         -200.0 * (0.3 - 0.1) * 0.2])
    np.testing.assert_allclose(dx[4:], 10.0 * (u[2:] - x[4:]))
    # a servo drive: the filtered measurements against the model
    servo = velocity_adaptive_loop(bandwidth=10.0, gamma=(20.0, 200.0),
                                   drive="servo")
    adaptive_loop_update(0.0, x, u, servo.outfcn.kernel.pack(servo.params,
                                                             1.0), dx)
    np.testing.assert_allclose(dx[2:4], [-20.0 * (0.4 - 0.5) * 0.6,
                                         -200.0 * (0.2 - 0.1) * 0.2])
    with pytest.raises(ValueError, match="drive"):
        velocity_adaptive_loop(drive="belt")


def test_projection_keeps_the_learned_efficiency_in_its_bounds():
    loop = velocity_adaptive_loop(efficiency_bounds=(0.1, 2.0))
    theta = loop.outfcn.kernel.pack(loop.params, 1.0)
    dx = np.empty(6)
    # k_r at 1 / 0.1 = 10 and the error pushes it up: the rate is zeroed
    adaptive_loop_update(0.0, np.array([0.0, 0.2, 1.0, 10.0, 0.0, 0.0]),
                         np.array([0.0, 0.2, 0.0, 0.0]), theta, dx)
    assert dx[3] == 0.0
    # a state beyond the bound (one Euler step too far) is used clamped
    y = loop.output(0.0, [0.0, 0.0, 1.0, 50.0, 0.0, 0.0],
                    [0.0, 0.1, 0.0, 0.0])
    assert y[1] == pytest.approx(1.0) and y[3] == pytest.approx(0.1)


def test_inner_loop_needs_measured_velocities():
    with pytest.raises(ValueError, match="inner_loop"):
        twr.simulate(twr.paper_scenario().replace(inner_loop="pi"), horizon=1.0)
    with pytest.raises(ValueError, match="time_constant"):
        twr.simulate(twr.paper_scenario().replace(
            robot=twr.RobotOptions(slip=(1.0, 0.5)), inner_loop="pi"), horizon=1.0)


def test_stepping_controller_takes_measured_velocity_only_with_a_loop():
    scenario = twr.paper_scenario().replace(robot=SKID, inner_loop="adaptive")
    controller = twr.TrackingController(scenario, 0.01)
    assert controller.inner_loop
    reference = [0.0, 2.0, 0.0, 2.0, 0.5]
    with pytest.raises(ValueError, match="measured_velocity"):
        controller.step(0.0, [0.2, 3.0, 1.5], reference)
    before = controller.state
    with pytest.raises(ValueError, match="measured_velocity"):
        controller.step(0.0, [0.2, 3.0, 1.5], reference, [np.nan, 0.0])
    assert all(np.array_equal(before[k], v)
               for k, v in controller.state.items())
    assert controller.last_time is None
    u_a, r_a = controller.step(0.0, [0.2, 3.0, 1.5], reference, [0.0, 0.0])
    assert np.isfinite([u_a, r_a]).all()
    assert controller.last_signals["u_a"] == u_a
    plain = twr.TrackingController(twr.paper_scenario(), 0.01)
    with pytest.raises(ValueError, match="no inner"):
        plain.step(0.0, [0.2, 3.0, 1.5], reference, [0.0, 0.0])


def test_stepping_controller_equals_the_sampled_loop_with_an_inner_loop():
    scenario = twr.paper_scenario().replace(robot=SKID, limits=LIMITS,
                                            inner_loop="pi")
    response = twr.simulate(scenario, horizon=1.0, sample_time=0.01)
    samples = response.samples
    controller = twr.TrackingController(scenario, 0.01)
    assert "u_a_true" in samples.input_labels
    # replay what the digital controller read, compare what it wrote
    read = dict(zip(samples.input_labels, samples.inputs))
    wrote = dict(zip(samples.output_labels, samples.outputs))
    for k, t in enumerate(samples.time[:-1]):
        posture = [read[s][k] for s in ("x_a", "y_a", "psi_a")]
        reference = [read[s][k] for s in ("x_b", "y_b", "psi_b", "u_b",
                                          "r_b")]
        velocity = [read["u_a_true"][k], read["r_a_true"][k]]
        u_a, r_a = controller.step(t, posture, reference, velocity)
        assert (u_a, r_a) == pytest.approx((wrote["u_a"][k],
                                            wrote["r_a"][k]), abs=1e-12)


def test_reference_model_is_shielded_only_when_asked():
    plain = twr.controller_blocks("mrac", twr.paper_scenario().replace(
        limits=LIMITS))
    shielded = twr.controller_blocks("mrac", twr.paper_scenario().replace(
        limits=CommandLimits(3.0, 2.0, shield=True)))
    refmodel = {b.name: b for b in plain.blocks}["refmodel"]
    assert "du[0]" not in refmodel.input_labels
    refmodel = {b.name: b for b in shielded.blocks}["refmodel"]
    assert list(refmodel.input_labels)[-2:] == ["du[0]", "du[1]"]
    with pytest.raises(TypeError, match="shield"):
        CommandLimits(1.0, 1.0, shield=1)


def test_shielded_reference_model_integrates_the_deficit():
    # finite differences of x_m against A_m x_m + B du, du = raw - clipped
    scenario = twr.paper_scenario().replace(
        limits=CommandLimits(2.1, 0.6, shield=True), output_spacing=0.001)
    response = twr.simulate(scenario, horizon=2.0, rtol=1e-10, atol=1e-12)
    labels = list(response.state_labels)
    xm = np.array([response.states[labels.index(f"refmodel_xm[{i}]")]
                   for i in range(3)])
    du = np.vstack([2.0 - _out(response, "u[0]") - _out(response, "u_a"),
                    0.5 - _out(response, "u[1]") - _out(response, "r_a")])
    assert np.max(np.abs(du)) > 0.1          # the limits bind
    t = response.time
    rate = (xm[:, 2:] - xm[:, :-2]) / (t[2:] - t[:-2])
    model = scenario.Am @ xm[:, 1:-1] + twr_input_matrix() @ du[:, 1:-1]
    smooth = np.all(np.abs(np.diff(du, axis=1)) < 0.05, axis=0)
    keep = smooth[1:] & smooth[:-1]
    np.testing.assert_allclose(rate[:, keep], model[:, keep], atol=2e-3)


@pytest.mark.parametrize("inner", ["pi", "adaptive"])
def test_generated_rhs_equals_the_loop_with_limits_and_an_inner_loop(inner):
    from mrac_control.engine.codegen import LoopCode

    scenario = twr.paper_scenario().replace(robot=SKID, limits=LIMITS,
                                            inner_loop=inner)
    loop, _ = twr.build_loop(scenario, "kanayama_i")
    code = LoopCode(loop)
    theta, module = code.theta({}, 50.0), code.module(False)
    rng = np.random.default_rng(3)
    for _ in range(5):
        z = rng.normal(size=loop.nstates)
        u = np.concatenate([rng.uniform(0.5, 3, 1), rng.uniform(-1, 1, 1),
                            rng.normal(size=loop.ninputs - 2)])
        dz, y = np.zeros(loop.nstates), np.zeros(loop.noutputs)
        sig = np.zeros(module.NSIG)
        module.rhs(1.0, z, u, theta, dz, sig)
        module.out_fn(1.0, z, u, theta, y, sig)
        np.testing.assert_allclose(dz, loop._rhs(1.0, z, u), rtol=1e-12,
                                   atol=1e-12)
        np.testing.assert_allclose(y, loop._out(1.0, z, u), rtol=1e-12,
                                   atol=1e-12)


def test_batch_agrees_with_the_loop_with_an_adaptive_inner_loop():
    from mrac_control import twr

    scenario = twr.paper_scenario().replace(horizon=5.0, robot=SKID, limits=LIMITS,
                                            inner_loop="adaptive")
    loop = twr.simulate(scenario, rtol=1e-10, atol=1e-12)
    batch = twr.batch.simulate_batch([scenario], rtol=1e-10, atol=1e-12)
    for name in ("x_e", "y_e", "Lambda_r"):
        np.testing.assert_allclose(batch.signal(name)[0], _out(loop, name),
                                   atol=1e-8)


def test_inner_loop_runs_on_the_dynamic_robot():
    # its torque loop delivers the commanded velocities (after a lag):
    # the efficiency learned on top of it is 1, and LQR tracks
    scenario = twr.paper_scenario().replace(robot=twr.DynamicRobot(),
                                            limits=CommandLimits(3.0, 3.0),
                                            inner_loop="adaptive")
    response = twr.simulate(scenario, horizon=10.0, controller="lqr")
    assert _out(response, "Lambda_r")[-1] == pytest.approx(1.0, abs=1e-3)
    assert np.hypot(_out(response, "x_e"), _out(response, "y_e"))[-1] < 1e-3


def test_mrac_saturation_refuses_command_limits_and_inner_loops():
    robot = twr.RobotOptions(max_wheel_speed=10.0, time_constant=0.1)
    for extra in ({"limits": LIMITS}, {"inner_loop": "pi"}):
        scenario = twr.paper_scenario().replace(robot=robot, **extra)
        with pytest.raises(ValueError, match="mrac_saturation"):
            twr.controller_blocks("mrac_saturation", scenario)


def test_integral_laws_refuse_too_few_inputs_for_their_limits():
    with pytest.raises(ValueError, match="inputs"):
        lqi_law(2.0, 0.5, limits=LIMITS, inputs=["x_e", "y_e", "psi_e"])
    with pytest.raises(ValueError, match="inputs"):
        kanayama_i_law(limits=LIMITS, inputs=["x_e", "y_e", "psi_e", "u_b"])


def test_last_signals_are_cleared_by_reset_and_load(tmp_path):
    controller = twr.TrackingController(twr.paper_scenario(), 0.01)
    controller.step(0.0, [0.2, 3.0, 1.5], [0.0, 2.0, 0.0, 2.0, 0.5])
    assert controller.last_signals
    controller.save(tmp_path / "state.json")
    controller.load(tmp_path / "state.json")
    assert controller.last_signals == {}
    controller.reset()
    assert controller.last_signals == {}
