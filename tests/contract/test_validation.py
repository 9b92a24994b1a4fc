"""Bad input to layers 1-3 gets a clear error that names the argument."""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.loop import TRACKING_OUTPUTS


def matched_plant():
    A = np.array([[0.0, 1.0], [2.0, -1.0]])
    B = np.array([[0.0], [1.0]])
    return ct.ss(A, B, np.eye(2), 0, inputs=["u[0]"], outputs=["x[0]", "x[1]"],
                 name="plant")


def test_complex_matrices_are_rejected_not_truncated():
    with pytest.raises(ValueError, match="Am: must be real"):
        mc.reference_model(np.diag([-1.0, -2.0 + 1j]), np.eye(2))
    # a complex dtype with zero imaginary parts is fine
    sys = mc.reference_model(np.diag([-1.0, -2.0]).astype(complex), np.eye(2))
    assert sys.A.dtype == float


def test_input_matrix_needs_a_column():
    with pytest.raises(ValueError, match="B: must have at least one column"):
        mc.adaptive_law(np.zeros((3, 0)), np.eye(3))


def test_misnamed_reference_model_is_rejected():
    plant = matched_plant()
    refmodel = mc.reference_model(-np.eye(2), np.eye(2, 1), outputs=["m0", "m1"])
    with pytest.raises(ValueError, match=r"refmodel: inputs must be \['r\[0\]'\]"):
        mc.create_mrac_iosystem(plant, refmodel)


def test_initial_state_rejects_nan_and_wrong_sizes():
    loop, _ = twr.build_loop(twr.paper_scenario())
    with pytest.raises(ValueError, match=r"values\['robot_a'\]: has non-finite"):
        mc.initial_state(loop, {"robot_a": [np.nan, 0, 0]})
    with pytest.raises(ValueError, match=r"values\['robot_a'\]: expected 3 entries"):
        mc.initial_state(loop, {"robot_a": [0, 0]})
    with pytest.raises(ValueError, match="values: no subsystem with states named"):
        mc.initial_state(loop, {"robot_c": [0, 0, 0]})


@pytest.mark.parametrize("kwargs, message", [
    (dict(method="lqr", Q=np.array([[1.0, 2, 0], [0, 1, 0], [0, 0, 1]])), "Q: must be symmetric"),
    (dict(method="lqr", Q=-np.eye(3)), "Q: must be positive semidefinite"),
    (dict(method="lqr", R=-np.eye(2)), "R: must be positive definite"),
    (dict(method="place", poles=[-1 + 1j, -2, -3]), "poles: complex poles must come in conjugate pairs"),
    (dict(method="place", poles=[-1, -2]), "poles: expected 3 poles"),
    (dict(method="pid"), "method: expected 'place' or 'lqr'"),
])
def test_matched_reference_model_checks_its_design_inputs(kwargs, message):
    with pytest.raises(ValueError, match=message):
        mc.matched_reference_model(twr.linearized_plant(2.0, 0.5), **kwargs)


def test_lqr_weight_that_leaves_an_integrator_undetectable():
    # Q = 0 leaves the heading integrator (psi_e' = u_2) unpenalised: no
    # stabilising Riccati solution exists.
    with pytest.raises(ValueError, match="Q: the LQR problem has no stabilising solution"):
        twr.lqr_law(2.0, 0.5, Q=np.zeros((3, 3)))


def test_velocity_function_of_the_wrong_shape():
    # checked when the scenario is created (at t = 0) ...
    with pytest.raises(ValueError, match="u_b: must return numbers shaped like"):
        twr.paper_scenario().replace(u_b=lambda t: np.ones(5))
    with pytest.raises(ValueError, match="r_b: is not finite"):
        twr.paper_scenario().replace(
            r_b=lambda t: np.full(np.shape(t), np.nan))
    # ... and on the whole time grid by simulate
    scenario = twr.paper_scenario().replace(
        r_b=lambda t: np.where(t > 0.5, np.nan, 0.5))
    with pytest.raises(ValueError, match="r_b: is not finite"):
        twr.simulate(scenario, horizon=1.0)


def test_twr_law_and_time_grid_arguments():
    with pytest.raises(ValueError, match="K2_0: expected a 2D matrix"):
        twr.twr_adaptive_law(np.eye(3), K2_0=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"K2_0: expected shape 2x\?"):
        twr.twr_adaptive_law(np.eye(3), K2_0=5.0)
    with pytest.raises(TypeError, match="horizon: expected a real number"):
        twr.time_points(twr.paper_scenario(), "5")
    with pytest.raises(TypeError, match="robot_a: expected a control IO system"):
        twr.tracking_loop(twr.lqr_law(2.0, 0.5), robot_a="unicycle")


def test_summary_of_a_diverged_response_says_so():
    t = np.linspace(0, 1, 3)
    outputs = np.zeros((9, 3))
    outputs[6, 2] = np.nan
    resp = ct.TimeResponseData(t, outputs, output_labels=TRACKING_OUTPUTS,
                               issiso=False)
    with pytest.raises(ValueError, match="response: the posture error is not finite"):
        twr.metrics.tracking_summary(resp)


def test_lyapunov_function_checks_the_ideal_gains():
    resp = twr.simulate(twr.paper_scenario(), horizon=0.1)
    with pytest.raises(ValueError, match="response: has no output 'x\\[0\\]'"):
        mc.lyapunov_function(resp, twr.twr_input_matrix(), np.eye(3),
                             np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.warns(UserWarning):
        lin = twr.simulate_linear(twr.paper_scenario(), horizon=0.1)
    with pytest.raises(ValueError, match="K1_star: expected shape 2x3"):
        mc.lyapunov_function(lin, twr.twr_input_matrix(), np.eye(3),
                             np.zeros((3, 3)), np.zeros((2, 3)))
