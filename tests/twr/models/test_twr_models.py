"""TWR blocks against independent computations (eqs. 3-8, 13, 15, 19)."""

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mrac_control import twr
from mrac_control.twr.models.posture import body_frame_error, wrap_angle


def test_unicycle_matches_kinematics(rng):
    robot = twr.unicycle("a")
    assert robot.input_labels == ["u_a", "r_a"]
    assert robot.state_labels == ["x_a", "y_a", "psi_a"]
    assert robot.output_labels == ["x_a", "y_a", "psi_a"]
    for _ in range(5):
        posture, vel = rng.normal(size=3) * [3, 3, 4], rng.normal(size=2)
        # Velocity of the body-frame unit vector e^{i psi} scaled by u.
        v = vel[0] * np.exp(1j * posture[2])
        np.testing.assert_allclose(robot.dynamics(0, posture, vel),
                                   [v.real, v.imag, vel[1]], atol=1e-14)
    assert twr.unicycle("b").input_labels == ["u_b", "r_b"]


def test_unicycle_on_a_circle_by_closed_form():
    # Constant (u, r): a circle of radius u / r; position in closed form.
    robot = twr.unicycle("b")
    t = np.linspace(0, 6, 61)
    resp = ct.input_output_response(robot, t, [2.0 * np.ones_like(t), 0.5 * np.ones_like(t)],
                                    [0.0, 2.0, 0.0], solve_ivp_kwargs=dict(rtol=1e-10, atol=1e-12))
    R = 4.0
    np.testing.assert_allclose(resp.outputs[0], R * np.sin(0.5 * t), atol=1e-7)
    np.testing.assert_allclose(resp.outputs[1], 2.0 + R * (1 - np.cos(0.5 * t)), atol=1e-7)


def test_posture_error_is_a_rotation_into_the_body_frame(rng):
    block = twr.posture_error()
    assert block.nstates == 0
    assert block.output_labels == ["x_e", "y_e", "psi_e"]
    for _ in range(5):
        pa, pb = rng.normal(size=3) * 3, rng.normal(size=3) * 3
        # Complex numbers: the world-frame offset rotated by -psi_a.
        z = ((pb[0] - pa[0]) + 1j * (pb[1] - pa[1])) * np.exp(-1j * pa[2])
        out = block.output(0, [], np.concatenate([pa, pb]))
        np.testing.assert_allclose(out, [z.real, z.imag, pb[2] - pa[2]], atol=1e-13)


def test_posture_error_wraps_only_when_asked():
    pa, pb = [0, 0, -3.0], [0, 0, 3.0]
    raw = twr.posture_error().output(0, [], pa + pb)[2]
    wrapped = twr.posture_error(wrap=True).output(0, [], pa + pb)[2]
    assert raw == pytest.approx(6.0)
    assert wrapped == pytest.approx(6.0 - 2 * np.pi)
    assert wrap_angle(np.pi) == pytest.approx(np.pi)
    assert wrap_angle(-np.pi) == pytest.approx(np.pi)


def test_error_dynamics_equal_finite_difference_of_eq13():
    # Drive both robots with arbitrary time-varying velocities, compute the
    # posture error by eq. 13 along the motion, and differentiate it.
    def vel(t):
        return (1.0 + 0.5 * np.sin(t), 0.8 * np.cos(0.7 * t),
                2.0 + 0.3 * np.cos(1.3 * t), 0.5 + 0.2 * np.sin(0.4 * t))

    def rhs(t, z):
        ua, ra, ub, rb = vel(t)
        return [ua * np.cos(z[2]), ua * np.sin(z[2]), ra,
                ub * np.cos(z[5]), ub * np.sin(z[5]), rb]

    t = np.linspace(0, 8, 81)
    sol = solve_ivp(rhs, (0, 8), [0.2, 3.0, np.pi / 2, 0.0, 2.0, 0.0], t_eval=t,
                    rtol=1e-12, atol=1e-12, dense_output=True)
    dyn = twr.error_dynamics()
    h = 1e-4
    for k in range(1, 80, 7):
        tk = t[k]
        err = [body_frame_error(sol.sol(tt)[:3], sol.sol(tt)[3:]) for tt in (tk - h, tk, tk + h)]
        fd = (err[2] - err[0]) / (2 * h)
        np.testing.assert_allclose(dyn.dynamics(tk, err[1], vel(tk)), fd, atol=1e-6)


@pytest.mark.parametrize("u_b, r_a", [(2.0, 0.5), (1.0, -0.3), (0.5, 0.0)])
def test_linearized_plant_equals_linearize_of_eq15(rng, u_b, r_a):
    plant = twr.linearized_plant(u_b, r_a)
    assert isinstance(plant, ct.StateSpace)
    assert plant.input_labels == ["u[0]", "u[1]"]
    assert plant.output_labels == ["x[0]", "x[1]", "x[2]"]
    # Linearise eq. 15 at zero error (x_e = y_e = psi_e = 0) around robot
    # velocities u_a = u_b, r_a; inputs (u_a, r_a, u_b, r_b).
    point = [0.0, 0.0, 0.0]
    lin = ct.linearize(twr.error_dynamics(), point, [u_b, r_a, u_b, r_a])
    # control.linearize uses a one-sided difference of step 1e-6.
    np.testing.assert_allclose(lin.A, plant.A, atol=1e-5)
    # u_1 = u_b - u_a, u_2 = r_b - r_a with u_b, r_b held: du_a = -u_1, dr_a = -u_2.
    to_velocities = np.array([[-1.0, 0.0], [0.0, -1.0], [0.0, 0.0], [0.0, 0.0]])
    np.testing.assert_allclose(lin.B @ to_velocities, plant.B, atol=1e-5)
    np.testing.assert_array_equal(plant.B, [[1, 0], [0, 0], [0, 1]])


def test_velocity_command_inverts_the_input_definition(rng):
    block = twr.velocity_command()
    ub, rb, u1, u2 = rng.normal(size=4)
    ua, ra = block.output(0, [], [ub, rb, u1, u2])
    assert ub - ua == pytest.approx(u1) and rb - ra == pytest.approx(u2)


def test_bad_operating_point_and_robot_name():
    with pytest.raises(ValueError, match="u_b, r_a: has non-finite"):
        twr.linearized_plant(np.nan, 0.5)
    with pytest.raises(ValueError, match="robot: expected a short identifier"):
        twr.unicycle("a b")
    with pytest.raises(TypeError, match="wrap: expected a bool"):
        twr.posture_error(wrap="yes")
