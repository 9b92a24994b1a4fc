"""Results as data: every simulation returns a `SimulationResponse`.

What a run found out (its divergence, scenario, samples, history, counts
and engine) is given to the response when it is built and read back
through read-only properties and one `info` mapping; copies keep it. A
block declares where its states start (``kernel_system(...,
initial_state=...)``), `mc.initial_state` reads it and every run starts
there. The numbers are derived apart from the package: an exponential
x' = x crossing its bound at ln(bound), the law's output u = -K1 x + K2 r
at t = 0 by hand, the sample times k Ts.
"""

import copy
import pickle

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.kernel.jit import NUMBA
from mrac_control.sim.response import SIMULATE_ENGINES
from mrac_control.kernel.kernel import Kernel, kernel_system, with_param_prefix
from mrac_control.blocks.concurrent import HistoryStack

ENGINES = [pytest.param(e, marks=pytest.mark.skipif(
    e == "compiled" and not NUMBA, reason="needs numba"))
    for e in SIMULATE_ENGINES]
BOUND = 10.0


def growth_loop():
    """x' = x, y = x, as a loop: x(t) = x0 e^t."""
    plant = ct.ss(1.0, 1.0, 1.0, 0.0, name="p", inputs="u", outputs="y",
                  states="x")
    return ct.interconnect([plant], inputs="u", outputs="y", name="growth")


def flagged_growth(engine, timepts=np.linspace(0.0, 3.0, 31)):
    return mc.simulate(growth_loop(), timepts, 0.0, [1.0], engine=engine,
                       guards=mc.Guards(bounds={"y": BOUND},
                                        on_divergence="flag"),
                       rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("engine", ENGINES)
def test_every_engine_returns_the_subclass_with_its_name(engine):
    resp = mc.simulate(growth_loop(), np.linspace(0.0, 1.0, 11), 0.0, [1.0],
                       engine=engine)
    assert isinstance(resp, mc.SimulationResponse)
    assert isinstance(resp, ct.TimeResponseData)
    assert resp.engine == engine == resp.info["engine"]
    assert not resp.diverged and resp.divergence is None
    # the python engine counts accepted steps, the generated ones rhs calls
    counted = "steps" if engine == "python" else "nfev"
    assert isinstance(resp.info[counted], int) and resp.info[counted] > 0
    np.testing.assert_allclose(resp.outputs, np.exp(resp.time), rtol=1e-5)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_diverging_run_carries_its_error_and_the_data_before_it(engine):
    resp = flagged_growth(engine)
    err = resp.divergence
    assert resp.diverged and isinstance(err, mc.DivergenceError)
    assert (err.reason, err.signal, err.bound) == ("bound", "y", BOUND)
    # e^t = 10 at t = ln 10; the compiled engine stops at the end of the
    # step that crosses
    assert err.time == pytest.approx(np.log(BOUND),
                                     abs=0.1 if engine == "compiled"
                                     else 1e-6)
    assert err.response is resp
    # the output times before the stop, with the values of e^t
    want = np.linspace(0.0, 3.0, 31)
    want = want[want < np.log(BOUND)]
    np.testing.assert_allclose(resp.time, want, atol=1e-12)
    np.testing.assert_allclose(resp.outputs, np.exp(want), rtol=1e-8)


def test_the_raised_error_carries_the_same_response_data():
    with pytest.raises(mc.DivergenceError) as info:
        mc.simulate(growth_loop(), np.linspace(0.0, 3.0, 31), 0.0, [1.0],
                    guards=mc.Guards(bounds={"y": BOUND}))
    partial = info.value.response
    assert isinstance(partial, mc.SimulationResponse)
    assert partial.divergence is info.value and partial.diverged
    np.testing.assert_allclose(partial.outputs, np.exp(partial.time),
                               rtol=1e-5)


def test_the_info_is_read_only():
    resp = flagged_growth("python")
    with pytest.raises(AttributeError):
        resp.diverged = False
    with pytest.raises(AttributeError):
        resp.divergence = None
    with pytest.raises(TypeError):
        resp.info["scenario"] = "other"


@pytest.mark.parametrize("make", [copy.copy, copy.deepcopy,
                                  lambda r: pickle.loads(pickle.dumps(r)),
                                  lambda r: r(squeeze=True)],
                         ids=["copy", "deepcopy", "pickle", "call"])
def test_the_info_survives_copies(make):
    resp = flagged_growth("python")
    other = make(resp)
    assert isinstance(other, mc.SimulationResponse)
    assert other.diverged and other.engine == "python"
    assert other.steps == resp.steps
    assert (other.divergence.reason, other.divergence.signal,
            other.divergence.time) == (resp.divergence.reason, "y",
                                       resp.divergence.time)
    np.testing.assert_array_equal(other.outputs, resp.outputs)


def test_a_deep_copy_keeps_the_error_pointing_at_its_response():
    resp = flagged_growth("python")
    other = copy.deepcopy(resp)
    assert other.divergence is not resp.divergence
    assert other.divergence.response is other


def test_plain_data_exports_keep_the_data_only():
    resp = flagged_growth("python")
    t, y = resp
    np.testing.assert_array_equal(t, resp.time)
    np.testing.assert_array_equal(y, resp.outputs)


def test_replace_changes_an_entry_and_refuses_an_unknown_one():
    resp = flagged_growth("python")
    again = resp.replace(steps=7)
    assert again.steps == 7 and resp.steps != 7
    assert again.divergence.response is again
    with pytest.raises(TypeError, match="^colour: not an entry"):
        resp.replace(colour="red")
    with pytest.raises(ValueError, match="^extra: entry names"):
        mc.SimulationResponse([0.0, 1.0], [0.0, 1.0], None, [0.0, 0.0],
                              extra={"scenario": 1})


def test_the_robot_run_keeps_its_scenario():
    sc = twr.paper_scenario()
    resp = twr.simulate(sc, horizon=0.5)
    assert isinstance(resp, mc.SimulationResponse)
    assert isinstance(resp.scenario, twr.Scenario)
    assert resp.scenario.name == "paper" and resp.engine == "python"
    assert twr.simulate(sc, horizon=0.5, engine="generated").engine == "generated"


def test_the_windup_restatement_is_the_responses_divergence():
    # wheels of at most 1 rad/s: the law winds up and the run stops when
    # u_a reaches the default windup bound (see test_bad_input)
    sc = twr.paper_scenario().replace(
        robot=twr.RobotOptions(max_wheel_speed=1.0))
    resp = twr.simulate(sc, guards=mc.Guards(on_divergence="flag"))
    assert resp.diverged and resp.divergence.reason == "windup"
    assert resp.divergence.response is resp
    assert resp.scenario.robot.max_wheel_speed == 1.0


def test_the_sampled_loop_keeps_its_samples_at_k_ts():
    Ts = 0.1
    resp = twr.simulate(twr.paper_scenario(), horizon=0.5, sample_time=Ts)
    assert isinstance(resp, mc.SimulationResponse)
    assert isinstance(resp.samples, ct.TimeResponseData)
    np.testing.assert_allclose(resp.samples.time, Ts * np.arange(5),
                               atol=1e-12)
    assert resp.scenario is not None and not resp.diverged


def test_a_sampled_loop_that_diverges_says_so():
    # x' = x + u under u = 0 from x0 = 1: x = e^t, checked at the samples
    # k Ts, first beyond the state bound 10 at the sample after ln 10
    plant = ct.ss(1.0, 1.0, 1.0, 0.0, name="p", inputs="u", outputs="y",
                  states="x")
    idle = ct.ss(0.0, 0.0, 0.0, 0.0, dt=0.1, name="idle", inputs="y",
                 outputs="u", states="z")
    resp = mc.simulate(mc.sampled_system(plant, idle),
                       np.linspace(0.0, 3.0, 31), 0.0, [1.0, 0.0],
                       guards=mc.Guards(state_bound=BOUND,
                                        on_divergence="flag"),
                       rtol=1e-8, atol=1e-10)
    err = resp.divergence
    assert resp.diverged and (err.reason, err.signal) == ("bound", "x")
    assert err.time == pytest.approx(0.1 * np.ceil(np.log(BOUND) / 0.1))
    assert err.value == pytest.approx(np.exp(err.time), rel=1e-5)
    assert err.response is resp and resp.time[-1] <= err.time
    np.testing.assert_allclose(resp.samples.time,
                               0.1 * np.arange(resp.samples.time.size))


def test_concurrent_learning_keeps_its_history():
    from mrac_control.examples.wing_rock import WING_ROCK_A, wing_rock_loop

    loop, x0, law = wing_rock_loop(True, concurrent_learning=(
        mc.concurrent_learning(4, sample_time=0.5, A=WING_ROCK_A)))
    resp = mc.simulate(loop, np.linspace(0.0, 1.0, 11), 0.0, x0)
    assert isinstance(resp, mc.SimulationResponse)
    assert isinstance(resp.history, HistoryStack)
    assert resp.engine == "python"


def test_a_batch_run_is_the_subclass_with_its_scenario():
    sc = twr.paper_scenario().replace(horizon=0.5)
    batch = twr.batch.simulate_batch([sc, sc.replace(gamma_x=2.0)],
                                engine="generated")
    run = batch.response(1)
    assert isinstance(run, mc.SimulationResponse)
    assert run.scenario is batch.scenarios[1]
    assert np.all(run.scenario.gamma_x == 2.0)
    assert run.engine == "generated" and run.nfev == batch.nfev[1]


def test_the_bullet_run_is_the_subclass_with_its_flags():
    pytest.importorskip("pybullet")
    from mrac_control.twr.bullet import simulate_bullet

    run = simulate_bullet("mrac", twr.circle(), horizon=0.5)
    assert isinstance(run, mc.SimulationResponse)
    assert run.engine == "bullet" and not run.diverged
    assert run.info["flipped"] is False and run.info["flip_time"] is None
    assert run.scenario is not None and run.info["robot"] is not None


# --- one name for a block's initial state ---------------------------------


def test_the_law_starts_a_run_at_its_declared_gains():
    # u = -K1 x + K2 r at t = 0, with x(0) = 0 except the plant's x0
    K1_0, K2_0 = np.array([[0.5, -0.25]]), np.array([[2.0]])
    plant = ct.ss([[0, 1], [0, -1]], [[0], [16]], np.eye(2), 0,
                  name="motor")
    law, loop = mc.create_mrac_iosystem(
        plant, mc.reference_model([[0, 1], [-4, -4]], [[0], [4]]),
        K1_0=K1_0, K2_0=K2_0, state_signals=["y[0]", "y[1]"],
        input_signals=["u[0]"])
    np.testing.assert_array_equal(mc.initial_state(law),
                                  [0.5, -0.25, 2.0])
    x0 = mc.initial_state(loop, {"motor": [1.0, 2.0]})
    for engine in ("python", "generated"):
        resp = mc.simulate(loop, np.linspace(0.0, 0.1, 3), 3.0,
                           {"motor": [1.0, 2.0]}, engine=engine)
        np.testing.assert_array_equal(resp.states[:, 0], x0)
        u0 = resp.outputs[list(resp.output_labels).index("u[0]"), 0]
        assert u0 == pytest.approx(-(0.5 * 1.0 - 0.25 * 2.0) + 2.0 * 3.0)


def test_the_mit_rule_starts_at_theta_0():
    # u = theta1 r - theta2 y = 0.5 * 1 - 1.5 * 0 at t = 0
    law = mc.mit_rule_law(2.0, gamma=1.0, theta_0=(0.5, 1.5))
    plant = ct.ss(-1.0, 2.0, 1.0, 0.0, name="plant", inputs="u",
                  outputs="y")
    model = ct.ss(-2.0, 2.0, 1.0, 0.0, name="model", inputs="r",
                  outputs="ym")
    loop = ct.interconnect([plant, model, law], inputs="r",
                           outputs=["y", "u"])
    resp = mc.simulate(loop, [0.0, 0.1], 1.0)
    assert resp.outputs[1, 0] == pytest.approx(0.5)
    np.testing.assert_array_equal(mc.initial_state(law), [0, 0, 0.5, 1.5])


def test_the_indirect_law_starts_at_its_estimates():
    A_0, B_0 = -np.eye(2), np.array([[0.0], [1.0]])
    law = mc.indirect_adaptive_law(-2 * np.eye(2), [[0.0], [2.0]], A_0=A_0,
                                   B_0=B_0)
    np.testing.assert_array_equal(mc.initial_state(law),
                                  [-1, 0, 0, -1, 0, 1, 0, 0])


def test_sampled_and_prefixed_laws_keep_the_declaration():
    law = mc.adaptive_law(np.eye(2), np.eye(2), K1_0=2 * np.eye(2))
    want = np.concatenate([(2 * np.eye(2)).ravel(), np.eye(2).ravel()])
    np.testing.assert_array_equal(mc.initial_state(law), want)
    sampled = mc.adaptive_law(np.eye(2), np.eye(2), K1_0=2 * np.eye(2),
                              dt=0.1)
    np.testing.assert_array_equal(mc.initial_state(sampled), want)
    np.testing.assert_array_equal(
        mc.initial_state(with_param_prefix(law, "inner_")), want)
    assert not hasattr(law, "initial_gains")


def test_a_block_without_a_declaration_starts_at_zero():
    plant = ct.ss(-1.0, 1.0, 1.0, 0.0)
    np.testing.assert_array_equal(mc.initial_state(plant), [0.0])


def _decay(t, x, u, theta, dx):
    dx[0] = -x[0]
    dx[1] = -x[1]


def _copy_state(t, x, u, theta, y):
    y[0] = x[0]


def _nothing(params, horizon):
    return np.zeros(0)


def test_a_declared_initial_state_of_the_wrong_size_is_refused():
    with pytest.raises(ValueError,
                       match=r"^initial_state: expected 2 entries, got 3"):
        kernel_system(Kernel(_decay, _copy_state, _nothing, False),
                      inputs=["u"], outputs=["y"], states=["a", "b"],
                      initial_state=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"^initial_state: a static block"):
        kernel_system(Kernel(None, _copy_state, _nothing), inputs=["u"],
                      outputs=["y"], initial_state=[1.0])


def test_a_kernel_block_starts_where_it_declares():
    # x' = -x from x(0) = (3, 4): y(0) = 3
    block = kernel_system(Kernel(_decay, _copy_state, _nothing, False),
                          inputs=["u"], outputs=["y"], states=["a", "b"],
                          initial_state=[3.0, 4.0], name="decay")
    loop = ct.interconnect([block], inputs="u", outputs="y")
    resp = mc.simulate(loop, [0.0, 1.0], 0.0, rtol=1e-10, atol=1e-12)
    assert resp.outputs[0] == 3.0
    assert resp.outputs[-1] == pytest.approx(3.0 * np.exp(-1.0))


def test_values_of_the_wrong_size_name_the_block():
    law, loop = mc.create_mrac_iosystem(
        ct.ss([[0, 1], [0, -1]], [[0], [16]], np.eye(2), 0, name="motor"),
        mc.reference_model([[0, 1], [-4, -4]], [[0], [4]]),
        state_signals=["y[0]", "y[1]"], input_signals=["u[0]"])
    with pytest.raises(ValueError, match=r"^values\['mrac'\]: expected 3"):
        mc.initial_state(loop, {"mrac": [1.0]})
    with pytest.raises(TypeError, match="^values: a dict of block names"):
        mc.initial_state(law, {"mrac": [1.0]})
