"""The MRAC laws hold their gains while the demand is clipped (hold_gains)."""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.control.adaptation_gate import (GATE_TIME_CONSTANT,
                                                      adaptation_gate,
                                                      gate_target)
from mrac_control.twr.models.limits import SATURATION_LAYER as GATE_LAYER

ROBOT = twr.RobotOptions(slip=(1.0, 0.4), time_constant=0.1)


def test_the_target_falls_linearly_over_the_layer_of_each_limit():
    assert gate_target(0.0, 0.0, 1.0, 2.0) == 1.0
    # half the layer of the speed limit 1 m/s: 0.5; the turn channel's
    # layer is 0.05 * 2 = 0.1 rad/s, so 0.08 rad/s leaves 0.2
    assert gate_target(0.5 * GATE_LAYER, 0.0, 1.0, 2.0) == pytest.approx(0.5)
    assert gate_target(0.0, -0.08, 1.0, 2.0) == pytest.approx(0.2)
    assert gate_target(0.5 * GATE_LAYER, -0.08, 1.0, 2.0) == pytest.approx(0.2)
    assert gate_target(1.0, 0.0, 1.0, 2.0) == 0.0
    # without limits (0) nothing is clipped: always 1
    assert gate_target(5.0, 5.0, 0.0, 0.0) == 1.0


def _gains(response):
    labels = list(response.state_labels)
    rows = [i for i, name in enumerate(labels)
            if name.startswith("mrac_K") or name.startswith("mrac_W")]
    return np.asarray(response.states)[rows]


def test_the_gate_is_a_first_order_lag_of_the_target():
    # closed form: g(t) = c + (g(0) - c) exp(-t / tau) for a constant
    # deficit; beyond the layer c = 0, inside it c = 1 - |du| / layer
    import control as ct

    gate = adaptation_gate(twr.CommandLimits(1.0, 2.0))
    t = np.linspace(0.0, 0.1, 101)
    for du, c in ((0.0, 1.0), (0.5, 0.0), (0.01, 1.0 - 0.01 / GATE_LAYER)):
        response = ct.input_output_response(
            gate, t, np.tile([[du], [0.0]], (1, t.size)), X0=[1.0],
            solve_ivp_kwargs=dict(rtol=1e-11, atol=1e-13))
        np.testing.assert_allclose(
            np.ravel(response.outputs),
            c + (1.0 - c) * np.exp(-t / GATE_TIME_CONSTANT),
            atol=1e-8)


def test_the_gains_stand_still_while_the_gate_is_closed():
    # the paper's start, a robot turning at 40 % of the command and a
    # 1 rad/s turn limit: the demand is clipped from about 1 s to the
    # end; the gain rates are the gate times the law's, so where the
    # gate is below 1e-8 the gains do not move, while without the gate
    # they keep adapting over the same times
    limits = twr.CommandLimits(speed=2.5, turn_rate=1.0, hold_gains=True)
    scenario = twr.paper_scenario().replace(horizon=10.0, limits=limits,
                                            robot=ROBOT)
    held = twr.simulate(scenario, rtol=1e-10, atol=1e-12,
                        guards=mc.Guards(on_divergence="flag"))
    labels = list(held.state_labels)
    gate = np.asarray(held.states)[labels.index("adaptation_gate_adapt")]
    closed = gate < 1e-8
    assert closed.mean() > 0.5
    assert np.ptp(_gains(held)[:, closed], axis=1).max() < 1e-6
    free = twr.simulate(scenario.replace(limits=twr.CommandLimits(2.5, 1.0)),
                        rtol=1e-10, atol=1e-12,
                        guards=mc.Guards(on_divergence="flag"))
    # (a diverging free run stops early: compare the times it reached)
    reached = closed[:len(free.time)]
    np.testing.assert_array_equal(free.time, held.time[:len(free.time)])
    assert np.ptp(_gains(free)[:, reached], axis=1).max() > 1e-2


@pytest.mark.parametrize("controller", ["mrac", "mrac_bias",
                                        "mrac_matched_bias", "mrac_integral"])
def test_every_mrac_law_reads_the_gate_and_others_do_not(controller):
    limits = twr.CommandLimits(3.0, 2.0, hold_gains=True)
    scenario = twr.paper_scenario().replace(limits=limits, robot=ROBOT)
    loop, _ = twr.build_loop(scenario, controller)
    assert "adaptation_gate_adapt" in loop.state_labels
    assert "adapt" in loop.syslist[[s.name for s in loop.syslist]
                                   .index("mrac")].input_labels
    plain, _ = twr.build_loop(scenario.replace(
        limits=twr.CommandLimits(3.0, 2.0)), controller)
    assert "adaptation_gate_adapt" not in plain.state_labels
    lqr, _ = twr.build_loop(scenario, "lqr")
    assert "adaptation_gate_adapt" not in lqr.state_labels


def test_the_gate_refuses_bad_arguments():
    with pytest.raises(TypeError, match="^limits"):
        adaptation_gate((1.0, 2.0))
    with pytest.raises(ValueError, match="^time_constant"):
        adaptation_gate(twr.CommandLimits(1.0, 2.0), time_constant=0.0)
    with pytest.raises(TypeError, match="^hold_gains"):
        twr.CommandLimits(1.0, 2.0, hold_gains=1)
    from mrac_control.twr.control.adaptation_gate import clip_gate
    with pytest.raises(TypeError, match="^limits"):
        clip_gate((1.0, 2.0))
    with pytest.raises(ValueError, match="^time_constant"):
        clip_gate(twr.CommandLimits(1.0, 2.0), time_constant=-1.0)


@pytest.mark.parametrize("hold", [True, "outward"], ids=["all", "outward"])
def test_the_batch_agrees_with_the_loop_when_holding_the_gains(hold):
    limits = twr.CommandLimits(3.0, 2.0, hold_gains=hold)
    scenario = twr.paper_scenario().replace(horizon=5.0, limits=limits,
                                            robot=ROBOT)
    loop = twr.simulate(scenario, rtol=1e-10, atol=1e-12)
    batch = twr.batch.simulate_batch([scenario], rtol=1e-10, atol=1e-12)
    for name in ("x_e", "y_e"):
        labels = list(loop.output_labels)
        np.testing.assert_allclose(batch.signal(name)[0],
                                   np.asarray(loop.outputs)[
                                       labels.index(name)], atol=1e-8)


def test_a_sampled_gate_lags_at_least_one_sample():
    # Euler on g' = (c - g) / tau: g+ = g + Ts (c - g) / tau overshoots
    # for Ts > tau (and oscillates for Ts > 2 tau); with tau = Ts it is
    # the one-sample delay g+ = c
    from mrac_control.twr.control.adaptation_gate import sampled_gate

    gate = adaptation_gate(twr.CommandLimits(1.0, 2.0))
    slow = sampled_gate(gate, 0.05)
    assert slow.params["gate_time_constant"] == 0.05
    assert sampled_gate(gate, 0.01).params["gate_time_constant"] == \
        GATE_TIME_CONSTANT
    other = twr.CommandLimits(1.0, 2.0)
    from mrac_control.twr.models.limits import limited_command
    command = limited_command(other)
    assert sampled_gate(command, 0.05) is command


def test_the_clip_is_signed_against_the_command_and_grows_over_the_layer():
    from mrac_control.twr.control.adaptation_gate import clip_target
    # the robot's demand above its limit (du > 0) is the law's output
    # below its own range (u_1 = u_b - u_a): a negative clip
    assert clip_target(0.0, 1.0) == 0.0
    assert clip_target(0.2 * GATE_LAYER, 1.0) == pytest.approx(-0.2)
    assert clip_target(-0.2 * GATE_LAYER * 2.0, 2.0) == pytest.approx(0.2)
    assert clip_target(3.0, 1.0) == -1.0
    assert clip_target(-3.0, 1.0) == 1.0
    assert clip_target(3.0, 0.0) == 0.0       # no limit: nothing clipped


def test_outward_holding_wires_a_clip_gate_into_every_mrac_law():
    limits = twr.CommandLimits(3.0, 2.0, hold_gains="outward")
    scenario = twr.paper_scenario().replace(limits=limits, robot=ROBOT)
    for controller in ("mrac", "mrac_matched_bias", "mrac_integral"):
        loop, _ = twr.build_loop(scenario, controller)
        assert {"clip_gate_clip[0]", "clip_gate_clip[1]"} <= set(
            loop.state_labels)
        assert "adaptation_gate_adapt" not in loop.state_labels
    lqr, _ = twr.build_loop(scenario, "lqr")
    assert not any(name.startswith("clip_gate") for name in lqr.state_labels)
    with pytest.raises(TypeError, match="^hold_gains: expected a bool or "
                                        "'outward', got 'out'"):
        twr.CommandLimits(1.0, 2.0, hold_gains="out")


def test_outward_holding_changes_nothing_inside_the_limits():
    # limits the paper's run never reaches: the clips stay 0, the run is
    # the run without holding (to the solver's tolerance: the two clip
    # states change its error norm, so its steps)
    wide = twr.paper_scenario().replace(horizon=3.0,
                                        limits=twr.CommandLimits(50.0, 50.0))
    free = twr.simulate(wide, rtol=1e-10, atol=1e-12)
    held = twr.simulate(wide.replace(limits=twr.CommandLimits(
        50.0, 50.0, hold_gains="outward")), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(_gains(held), _gains(free), atol=1e-8)
    labels = list(held.state_labels)
    assert not np.any(np.asarray(held.states)[
        labels.index("clip_gate_clip[0]")])


def test_outward_holding_keeps_the_clipped_gains_from_winding_up():
    # the turn channel clips from about 1 s (robot turning at 40 % of the
    # command, 1 rad/s limit): where the clip is full, the law's turn
    # output u_2 = r_b - r_a may move only back inside, so the demand
    # r_a stays nearer the limit than with free adaptation
    limits = twr.CommandLimits(speed=2.5, turn_rate=1.0, hold_gains="outward")
    scenario = twr.paper_scenario().replace(horizon=10.0, limits=limits,
                                            robot=ROBOT)
    held = twr.simulate(scenario, rtol=1e-10, atol=1e-12,
                        guards=mc.Guards(on_divergence="flag"))
    labels = list(held.state_labels)
    clip = np.asarray(held.states)[labels.index("clip_gate_clip[1]")]
    assert (np.abs(clip) > 0.999).mean() > 0.3
    free = twr.simulate(scenario.replace(limits=twr.CommandLimits(2.5, 1.0)),
                        rtol=1e-10, atol=1e-12,
                        guards=mc.Guards(on_divergence="flag"))
    peak = {name: np.max(np.abs(run.outputs["u[1]"]))
            for name, run in (("held", held), ("free", free))}
    assert peak["held"] < peak["free"]
