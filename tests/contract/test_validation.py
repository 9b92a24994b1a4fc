"""Bad input to layers 1-3 gets a clear error that names the argument."""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.loop import TRACKING_OUTPUTS
from mrac_control._validation import (as_matrix, as_positive_pair,
                                      as_positive_scalar, as_real_list,
                                      as_sample_time, as_sample_vector,
                                      as_square_matrix, as_vector,
                                      check_continuous, check_discrete,
                                      check_hurwitz, check_schur)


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


# ----------------------------------------------------------------------
# The argument checks of `mrac_control._validation`, case by case.
#
# Each helper on its accepted shapes and at its boundaries: a column
# vector where the shape asks for one column, a scalar pair, an
# eigenvalue just inside the Hurwitz margin, the time bases of
# `check_discrete`, NaN everywhere a bound is compared.

def test_as_matrix_shapes():
    np.testing.assert_array_equal(as_matrix(2.0, "A"), [[2.0]])
    np.testing.assert_array_equal(as_matrix([1, 2], "b", (None, 1)), [[1.0], [2.0]])
    np.testing.assert_array_equal(as_matrix([1, 2], "c", (1, None)), [[1.0, 2.0]])
    assert as_matrix([[1, 2]], "A").dtype == float
    np.testing.assert_array_equal(as_matrix([1 + 0j, 2], "A", (1, 2)),
                                  [[1.0, 2.0]])
    with pytest.raises(ValueError, match=r"^A: expected shape 2x\?, got 3x1"):
        as_matrix(np.ones((3, 1)), "A", (2, None))
    with pytest.raises(ValueError, match="^A: expected a 2D matrix"):
        as_matrix([1, 2], "A")
    with pytest.raises(ValueError, match="^A: must be real"):
        as_matrix([[1j]], "A")
    with pytest.raises(TypeError, match="^A: expected a matrix, got None"):
        as_matrix(None, "A")
    with pytest.raises(ValueError, match="^A: has non-finite"):
        as_matrix([[np.nan]], "A")
    with pytest.raises(ValueError, match="^A: must have at least one column"):
        as_matrix(np.zeros((2, 0)), "A")
    with pytest.raises(ValueError, match="^A: must be square, got 2x3"):
        as_square_matrix(np.ones((2, 3)), "A")


def test_as_vector_and_lists():
    np.testing.assert_array_equal(as_vector(3, "v"), [3.0])
    np.testing.assert_array_equal(as_vector([1, 2], "v", 2), [1.0, 2.0])
    with pytest.raises(ValueError, match="^v: expected 3 entries, got 2"):
        as_vector([1, 2], "v", 3)
    with pytest.raises(ValueError, match="^v: expected a 1D vector"):
        as_vector([[1, 2]], "v")
    with pytest.raises(ValueError, match="^v: has non-finite"):
        as_vector([1.0, np.nan], "v")
    np.testing.assert_array_equal(as_sample_vector([1, 2], "m", 2), [1.0, 2.0])
    with pytest.raises(ValueError, match=r"^m: expected 2 entries, got an "
                       r"array of shape \(3,\)"):
        as_sample_vector([1, 2, 3], "m", 2)
    with pytest.raises(ValueError, match="^m: has non-finite"):
        as_sample_vector([1, np.nan], "m", 2)
    with pytest.raises(TypeError, match="^m: expected 2 numbers, got None"):
        as_sample_vector(None, "m", 2)
    np.testing.assert_array_equal(as_real_list([1, 2.5], "l"), [1.0, 2.5])
    with pytest.raises(TypeError, match="^l: expected a list of numbers, got str"):
        as_real_list("12", "l")
    with pytest.raises(TypeError, match=r"^l\[1\]: expected a real number"):
        as_real_list([1, True], "l")


def test_scalars_and_pairs():
    assert as_positive_scalar(0, "g", allow_zero=True) == 0.0
    with pytest.raises(ValueError, match="^g: must be > 0, got 0.0"):
        as_positive_scalar(0, "g")
    with pytest.raises(ValueError, match="^g: must be >= 0, got -1.0"):
        as_positive_scalar(-1, "g", allow_zero=True)
    with pytest.raises(ValueError, match="^g: must be finite"):
        as_positive_scalar(np.nan, "g")
    with pytest.raises(TypeError, match="^g: expected a real number"):
        as_positive_scalar(True, "g")
    np.testing.assert_array_equal(as_positive_pair(2, "k"), [2.0, 2.0])
    np.testing.assert_array_equal(as_positive_pair([1, 3], "k"), [1.0, 3.0])
    with pytest.raises(ValueError, match=r"^k: entries must be > 0, got \[1.0, 0.0\]"):
        as_positive_pair([1, 0], "k")
    assert as_sample_time(None, "dt") is None and as_sample_time(0, "dt") is None
    assert as_sample_time(0.1, "dt") == 0.1
    with pytest.raises(ValueError, match="^dt: needs a sample time"):
        as_sample_time(True, "dt")
    with pytest.raises(ValueError, match="^dt: must be > 0"):
        as_sample_time(0, "dt", allow_continuous=False)


def test_hurwitz_margin_scales_with_the_largest_entry_above_one():
    # margin = 1e-10 * max(1, max|A|): -1.02e-10 is stable, -0.98e-10 not
    check_hurwitz(np.array([[-1.02e-10]]), "A")
    with pytest.raises(ValueError, match="^A: not Hurwitz"):
        check_hurwitz(np.array([[-0.98e-10]]), "A")
    big = np.array([[-1e3, 0.0], [0.0, -1.02e-7]])      # margin 1e-7
    check_hurwitz(big, "A")
    big[1, 1] = -0.98e-7
    with pytest.raises(ValueError, match=r"^A: not Hurwitz.*-9\.8e-08"):
        check_hurwitz(big, "A")


def test_schur_boundary_on_the_unit_circle():
    check_schur(np.diag([0.999, -0.5]), "Ad")
    with pytest.raises(ValueError, match=r"^Ad: not Schur stable.*\|z\| >= 1: "
                       r"-1\+0j"):
        check_schur(np.diag([0.5, -1.0]), "Ad")


def test_time_bases():
    cont = ct.ss(-1, 1, 1, 0, name="c")
    disc = ct.ss(0.5, 1, 1, 0, dt=0.1, name="d")
    static = ct.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), 2.0,
                   dt=0, name="k")
    check_continuous(cont, "plant")
    check_continuous(static, "plant")
    with pytest.raises(ValueError, match="^plant: must be a continuous-time "
                       "system, got 'd' with dt=0.1"):
        check_continuous(disc, "plant")
    check_discrete(disc, "controller", 0.1)
    check_discrete(static, "controller", 0.1)
    check_discrete(ct.ss(0.5, 1, 1, 0, dt=True), "controller", 0.1)
    with pytest.raises(ValueError, match="^controller: must be a discrete-time "
                       "system with dt=0.2, got 'd', sampled at dt=0.1"):
        check_discrete(disc, "controller", 0.2)
    with pytest.raises(ValueError, match="^controller: .*got 'c', continuous-time"):
        check_discrete(cont, "controller", 0.1)


def test_check_spd_names_the_smallest_eigenvalue():
    from mrac_control._validation import check_spd

    # diag(1, -2): eigenvalue -2; [[2, 1], [1, 2]] has 1 and 3
    with pytest.raises(ValueError, match=r"^M: must be positive definite; "
                                         r"smallest eigenvalue is -2$"):
        check_spd(np.diag([1.0, -2.0]), "M")
    with pytest.raises(ValueError, match=r"^M: must be positive semidefinite; "
                                         r"smallest eigenvalue is -2$"):
        check_spd(np.diag([1.0, -2.0]), "M", semidefinite=True)
    np.testing.assert_allclose(check_spd(np.array([[2.0, 1.0], [1.0, 2.0]]),
                                         "M"), [1.0, 3.0])
    # within the tolerance of a semidefinite check: -0.5e-10 passes
    check_spd(np.diag([1.0, -0.5e-10]), "M", semidefinite=True)
