"""Baseline laws: LQR, pole placement and Kanayama et al. (1990)."""

import control as ct
import numpy as np
import pytest
import scipy.linalg

from mrac_control.twr.metrics import position_error
from mrac_control.twr import (CONTROLLERS, controller_blocks, error_dynamics,
                              kanayama_law, lqr_law, paper_scenario,
                              place_law, simulate, velocity_command)
from mrac_control.twr.control.baselines import KANAYAMA_GAINS
from mrac_control.twr.scenarios import line_scenario

ERRORS = ["x_e", "y_e", "psi_e"]


def plant_by_hand(u_b, r_b):
    """A and B of eq. 19 at r_a = r_b, typed from the paper."""
    A = np.array([[0.0, r_b, 0.0], [-r_b, 0.0, u_b], [0.0, 0.0, 0.0]])
    B = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    return A, B


def error_loop(law):
    """Posture-error dynamics (eq. 15) closed with a law; inputs u_b, r_b."""
    return ct.interconnect([error_dynamics(), velocity_command(), law],
                           inputs=["u_b", "r_b"], outputs=ERRORS)


def linearised_loop(law, u_b, r_b):
    """Jacobian of the error loop at zero error, an equilibrium of eq. 15.

    At x_e = y_e = psi_e = 0 each law outputs u = 0, so u_a = u_b and
    r_a = r_b, and eq. 15 gives zero derivatives for constant u_b, r_b.
    """
    loop = error_loop(law)
    assert np.allclose(loop.dynamics(0.0, np.zeros(3), [u_b, r_b]), 0.0)
    return ct.linearize(loop, np.zeros(3), [u_b, r_b]).A


# --- LQR -----------------------------------------------------------------

@pytest.mark.parametrize("u_b, r_b", [(2.0, 0.5), (1.0, 0.0), (0.5, -1.0)])
def test_lqr_gain_is_lqr_of_linearised_plant(u_b, r_b):
    A, B = plant_by_hand(u_b, r_b)
    Q, R = np.diag([4.0, 2.0, 1.0]), np.array([[2.0, 0.3], [0.3, 1.0]])
    K_ref, _, _ = ct.lqr(A, B, Q, R)
    law = lqr_law(u_b, r_b, Q=Q, R=R)
    np.testing.assert_allclose(law.params["K"], K_ref, rtol=1e-9, atol=1e-12)
    x = np.array([0.3, -1.2, 0.7])   # the block computes u = -K x
    np.testing.assert_allclose(law.output(0.0, [], x), -K_ref @ x,
                               rtol=1e-9, atol=1e-12)
    # and both are the Riccati solution computed by scipy alone
    S = scipy.linalg.solve_continuous_are(A, B, Q, R)
    np.testing.assert_allclose(law.params["K"], np.linalg.solve(R, B.T @ S),
                               rtol=1e-7, atol=1e-9)


def test_lqr_defaults_are_identity_weights():
    A, B = plant_by_hand(2.0, 0.5)
    K_ref, _, _ = ct.lqr(A, B, np.eye(3), np.eye(2))
    law = lqr_law(2.0, 0.5)
    np.testing.assert_allclose(law.params["K"], K_ref, rtol=1e-9)
    assert law.name == "lqr"
    assert list(law.input_labels) == ERRORS
    assert list(law.output_labels) == ["u[0]", "u[1]"]
    assert law.nstates == 0
    # a scalar weight is that multiple of the identity
    K3, _, _ = ct.lqr(A, B, 3.0 * np.eye(3), np.eye(2))
    np.testing.assert_allclose(lqr_law(2.0, 0.5, Q=3.0).params["K"], K3, rtol=1e-9)


def test_lqr_loop_linearisation_is_A_minus_BK():
    u_b, r_b = 2.0, 0.5
    A, B = plant_by_hand(u_b, r_b)
    law = lqr_law(u_b, r_b)
    np.testing.assert_allclose(linearised_loop(law, u_b, r_b),
                               A - B @ law.params["K"], atol=1e-5)


# --- pole placement -------------------------------------------------------

@pytest.mark.parametrize("poles", [[-10.0, -2.0, -50.0],
                                   [-1.0 + 1.0j, -1.0 - 1.0j, -3.0],
                                   [-4.0, -4.0, -1.0]])
@pytest.mark.parametrize("u_b, r_b", [(2.0, 0.5), (2.0, 0.0)])
def test_place_loop_has_requested_poles(poles, u_b, r_b):
    law = place_law(u_b, r_b, poles)
    eigs = np.linalg.eigvals(linearised_loop(law, u_b, r_b))
    np.testing.assert_allclose(np.sort_complex(eigs),
                               np.sort_complex(np.array(poles, complex)),
                               rtol=1e-4, atol=1e-4)


def test_place_controller_defaults_to_reference_model_poles():
    scenario = paper_scenario()            # Am = diag(-10, -2, -50)
    (law,), x0 = controller_blocks("place", scenario)
    assert x0 == {}
    u_b, r_b = 2.0, 0.5                    # the paper's operating point
    eigs = np.sort(np.linalg.eigvals(linearised_loop(law, u_b, r_b)).real)
    np.testing.assert_allclose(eigs, [-50.0, -10.0, -2.0], rtol=1e-4)


# --- Kanayama ---------------------------------------------------------------

def test_kanayama_output_is_the_formula(rng):
    Kx, Ky, Kth = 3.0, 7.0, 2.5
    law = kanayama_law(Kx, Ky, Kth)
    command = ct.interconnect(
        [law, velocity_command()],
        inputs=["x_e", "y_e", "psi_e", "u_b", "r_b"], outputs=["u_a", "r_a"])
    for _ in range(20):
        xe, ye, psie = rng.uniform(-2, 2, 3)
        psie *= 2                           # beyond +-pi as well
        ub, rb = rng.uniform(-3, 3, 2)
        u_a = ub * np.cos(psie) + Kx * xe
        r_a = rb + ub * (Ky * ye + Kth * np.sin(psie))
        out = law.output(0.0, [], [xe, ye, psie, ub])
        np.testing.assert_allclose(out, [ub - u_a, rb - r_a], rtol=1e-12,
                                   atol=1e-12)
        np.testing.assert_allclose(
            command.output(0.0, [], [xe, ye, psie, ub, rb]), [u_a, r_a],
            rtol=1e-12, atol=1e-12)


def test_kanayama_linearisation_by_hand():
    # d/dx of eq. 15 with u_a, r_a of the law, at zero error:
    # x_e' = r_b y_e - Kx x_e, y_e' = -r_b x_e + u_b psi_e,
    # psi_e' = -u_b (Ky y_e + Kth psi_e)
    u_b, r_b = 2.0, 0.5
    law = kanayama_law()
    Kx, Ky, Kth = (KANAYAMA_GAINS[k] for k in ("Kx", "Ky", "Ktheta"))
    assert law.params == KANAYAMA_GAINS
    expected = np.array([[-Kx, r_b, 0.0], [-r_b, 0.0, u_b],
                         [0.0, -u_b * Ky, -u_b * Kth]])
    np.testing.assert_allclose(linearised_loop(law, u_b, r_b), expected,
                               rtol=1e-4, atol=1e-4)


def test_kanayama_default_pair_is_critically_damped():
    # on a straight line the pair solves s^2 + u_b Kth s + u_b^2 Ky = 0
    u_b = 2.0
    eigs = np.linalg.eigvals(linearised_loop(kanayama_law(), u_b, 0.0))
    np.testing.assert_allclose(np.sort(eigs.real), [-16.0, -16.0, -10.0],
                               rtol=1e-2)
    np.testing.assert_allclose(eigs.imag, 0.0, atol=0.3)


# --- on the nonlinear robot ------------------------------------------------

@pytest.mark.parametrize("name", ["lqr", "place", "kanayama"])
def test_baseline_tracks_paper_scenario(name):
    response = simulate(paper_scenario(), horizon=6.0, controller=name)
    error = position_error(response)
    assert error[0] == pytest.approx(np.hypot(1.0, 0.2))
    # inside 5 cm for the whole last second, not only at the end
    assert error[response.time >= 5.0].max() < 0.05


def test_user_block_takes_the_law_place():
    law = lqr_law(2.0, 0.0, Q=np.diag([10.0, 10.0, 1.0]), name="my_lqr")
    response = simulate(line_scenario(), horizon=5.0, controller=law)
    assert position_error(response)[-1] < 0.05


def test_registered_names():
    assert {"mrac", "lqr", "place", "kanayama"} <= set(CONTROLLERS)


# --- bad input ---------------------------------------------------------------

@pytest.mark.parametrize("kwargs, pattern", [
    ({"Q": np.eye(2)}, r"^Q: expected shape 3x3"),
    ({"Q": np.diag([1.0, -1.0, 1.0])}, r"^Q: must be positive semidefinite"),
    ({"Q": [[1, 2, 0], [0, 1, 0], [0, 0, 1]]}, r"^Q: must be symmetric"),
    ({"R": np.eye(3)}, r"^R: expected shape 2x2"),
    ({"R": np.diag([1.0, 0.0])}, r"^R: must be positive definite"),
    ({"R": -1.0}, r"^R: must be > 0"),
])
def test_lqr_bad_weights(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        lqr_law(2.0, 0.5, **kwargs)


@pytest.mark.parametrize("poles, pattern", [
    ([-1.0, -2.0], r"^poles: expected 3 poles"),
    (np.ones((3, 1)), r"^poles: expected 3 poles"),
    ([-1.0, -2.0, 0.5], r"^poles: must have negative real parts"),
    ([-1.0 + 1j, -1.0 + 1j, -2.0], r"^poles: complex poles must come"),
    ([-2.0, -2.0, -2.0], r"^poles: cannot be placed"),
    ([-1.0, np.nan, -2.0], r"^poles: has non-finite"),
])
def test_place_bad_poles(poles, pattern):
    with pytest.raises(ValueError, match=pattern):
        place_law(2.0, 0.5, poles)


def test_place_controller_passes_poles_on():
    with pytest.raises(ValueError, match=r"^poles:"):
        controller_blocks("place", paper_scenario(), poles=[-1.0, -2.0])


def test_uncontrollable_operating_point():
    for make in (lambda: lqr_law(0.0, 0.0),
                 lambda: place_law(0.0, 0.0, [-1, -2, -3])):
        with pytest.raises(ValueError, match=r"^u_b, r_b: .*not controllable"):
            make()


@pytest.mark.parametrize("kwargs, pattern", [
    ({"Kx": -1.0}, r"^Kx: must be > 0"), ({"Ky": 0.0}, r"^Ky: must be > 0"),
    ({"Ktheta": np.inf}, r"^Ktheta: must be finite"),
])
def test_kanayama_bad_gains(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        kanayama_law(**kwargs)


def test_kanayama_gain_type():
    with pytest.raises(TypeError, match=r"^Kx:"):
        kanayama_law(Kx="10")


def test_unknown_controller_name():
    with pytest.raises(ValueError, match=r"^controller: unknown name 'pid'"):
        simulate(paper_scenario(), horizon=1.0, controller="pid")
