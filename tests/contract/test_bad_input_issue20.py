"""Bad inputs of issue 20, item 8: each named, or its meaning documented.

Each case is the call a new user tried; the test checks the error names
the argument (or, for a documented meaning, that the behaviour is the
documented one).
"""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.examples.astrom import (_AM, _siso_blocks, astrom_reference,
                                          astrom_time)
from mrac_control.sim.params import known_params
from mrac_control.twr.metrics import tracking_summary


def test_gain_trajectories_of_an_array_names_response():
    with pytest.raises(TypeError, match="^response: expected a simulation "
                                        "response .* got ndarray"):
        mc.gain_trajectories(np.zeros(3))


def test_reference_model_report_blames_a_plant_of_another_size():
    refm = mc.reference_model(np.diag([-10.0, -2.0, -50.0]), np.eye(3))
    plant = ct.ss(-np.eye(2), np.eye(2), np.eye(2), 0)
    with pytest.raises(ValueError, match="^plant: expected 3 states, as the "
                                         "reference model, got 2"):
        mc.reference_model_report(refm, np.diag([100.0, 10, 10]),
                                  plant=plant)


def test_adaptive_law_dt_zero_is_continuous_time_as_documented():
    B, P = np.array([[0.0], [1.0]]), np.eye(2)
    law = mc.adaptive_law(B, P, dt=0)
    assert law.isctime() and law.dt == mc.adaptive_law(B, P).dt == 0
    assert "0 is python-control's continuous" in mc.adaptive_law.__doc__
    with pytest.raises(ValueError, match="^discretization: needs a sample "
                                         "time"):
        mc.adaptive_law(B, P, dt=0, discretization="trapezoidal")


def mit_loop(gamma=1.0):
    plant, model = _siso_blocks()
    law = mc.mit_rule_law(-_AM, gamma=gamma)
    return ct.interconnect([plant, model, law], inputs=["r"],
                           outputs=["y", "ym", "u"], name="astrom")


@pytest.mark.parametrize("engine", ["python", "generated", "compiled"])
def test_a_misspelt_run_time_parameter_is_refused_on_every_engine(engine):
    loop = mit_loop()
    t = astrom_time(2.0)
    with pytest.raises(ValueError) as info:
        mc.simulate(loop, t, astrom_reference(t), params={"gamma": 5},
                    engine=engine)
    message = str(info.value)
    assert message.startswith("params: unknown parameter 'gamma'")
    assert "did you mean 'mit_gamma'?" in message
    assert "'mit_gamma'" in message and "'mit_am'" in message


def test_the_declared_parameter_name_reaches_the_law():
    t = astrom_time(5.0)
    r = astrom_reference(t)
    by_params = mc.simulate(mit_loop(1.0), t, r, params={"mit_gamma": 5.0})
    built = mc.simulate(mit_loop(5.0), t, r)
    np.testing.assert_allclose(by_params.outputs["y"], built.outputs["y"],
                               rtol=1e-12, atol=1e-12)
    assert known_params(mit_loop()) >= {"mit_gamma", "mit_am"}


def test_a_sampled_loop_knows_its_plant_and_controller_parameters():
    # x' = u, u[k] = -k x[k] every 0.1 s: x[k+1] = (1 - 0.1 k) x[k]
    plant = ct.ss(0, 1, 1, 0, inputs="u", outputs="y", name="p")
    gain = ct.nlsys(None, lambda t, x, u, p: -p["k"] * u, inputs="y",
                    outputs="u", dt=0.1, params={"k": 2.0}, name="c")
    loop = mc.sampled_system(plant, gain)
    t = np.linspace(0, 1, 11)
    run = mc.simulate(loop, t, 0.0, [1.0], params={"k": 1.0})
    assert run.states[0, -1] == pytest.approx(0.9 ** 10, rel=1e-12)
    with pytest.raises(ValueError, match=r"^params: unknown parameter 'kk'"
                                         r".*did you mean 'k'\?"):
        mc.simulate(loop, t, 0.0, [1.0], params={"kk": 1.0})


def test_indirect_law_documents_what_b0_of_the_wrong_sign_means():
    # B_0 states the sign of the input gain: the projection keeps B_hat
    # on its side, lambda_min(sym(B_0' B_hat)) >= b_min, whatever the
    # plant (here b = +2, B_0 = -1, b_min = 0.1 by default)
    doc = mc.indirect_adaptive_law.__doc__
    assert "the sign (direction) of its input gain" in doc
    plant = ct.ss([[-1.0]], [[2.0]], [[1.0]], 0, inputs=["u[0]"],
                  outputs=["x[0]"], name="plant")
    law = mc.indirect_adaptive_law([[-2.0]], [[2.0]], A_0=[[0.0]],
                                   B_0=[[-1.0]])
    loop = ct.interconnect([plant, law], inputs=["r[0]"],
                           outputs=["x[0]", "u[0]"], name="wrong_sign")
    t = np.linspace(0, 10, 201)
    resp = mc.simulate(loop, t, np.sign(np.sin(t)),
                       guards=mc.Guards(on_divergence="flag"))
    b_hat = np.asarray(resp.states)[
        resp.state_labels.index("indirect_B_hat[0,0]")]
    # on the set up to the solver's tolerance; never near b = +2
    assert np.all(-b_hat >= 0.1 * (1 - 1e-3))
    assert resp.diverged


def test_concurrent_learning_refuses_a_non_hurwitz_am():
    with pytest.raises(ValueError, match="^Am: "):
        mc.concurrent_learning(Am=[[1.0, 0.0], [0.0, -1.0]], Bm=np.eye(2))
    with pytest.raises(ValueError, match="^Am: "):
        mc.concurrent_learning(Am=np.ones((2, 3)), Bm=np.eye(2))


def test_tracking_summary_does_not_report_the_inner_loop_gains():
    scenario = twr.paper_scenario().replace(
        robot=twr.DynamicRobot(inner="mrac"))
    lqr = twr.simulate(scenario, horizon=0.5, controller="lqr")
    assert any(label.startswith("robot_a_") and "K1[" in label
               for label in lqr.state_labels)
    summary = tracking_summary(lqr)
    assert "K1" not in summary and "K2" not in summary
    mrac = twr.simulate(scenario, horizon=0.5)
    K1 = np.asarray(mrac.states)[[mrac.state_labels.index(f"mrac_K1[{j},{i}]")
                                  for j in range(2) for i in range(3)], -1]
    np.testing.assert_array_equal(np.ravel(tracking_summary(mrac)["K1"]), K1)
