"""The interconnected tracking loop and the paper's scenario."""

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr


def hand_written_rhs(z, ub, rb, r, P, labels):
    """The closed MRAC tracking loop, written out from docs/paper_reading.md."""
    s = dict(zip(labels, z))
    pa = np.array([s["robot_a_x_a"], s["robot_a_y_a"], s["robot_a_psi_a"]])
    pb = np.array([s["robot_b_x_b"], s["robot_b_y_b"], s["robot_b_psi_b"]])
    xm = np.array([s[f"refmodel_xm[{i}]"] for i in range(3)])
    K1 = np.array([[s[f"mrac_K1[{j},{i}]"] for i in range(3)] for j in range(2)])
    K2 = np.array([[s[f"mrac_K2[{j},{k}]"] for k in range(3)] for j in range(2)])
    c, sn = np.cos(pa[2]), np.sin(pa[2])
    d = pb - pa
    x = np.array([c * d[0] + sn * d[1], -sn * d[0] + c * d[1], d[2]])
    u = -K1 @ x + K2 @ r
    ua, ra = ub - u[0], rb - u[1]
    Pe = P @ (x - xm)
    BtPe = np.array([Pe[0], Pe[2]])          # (B^T B)^-1 B^T = B^T for eq. 19's B
    Am, Bm = np.diag([-10.0, -2.0, -50.0]), np.eye(3)
    d = {
        "robot_a_x_a": ua * np.cos(pa[2]), "robot_a_y_a": ua * np.sin(pa[2]),
        "robot_a_psi_a": ra,
        "robot_b_x_b": ub * np.cos(pb[2]), "robot_b_y_b": ub * np.sin(pb[2]),
        "robot_b_psi_b": rb,
    }
    d.update({f"refmodel_xm[{i}]": v for i, v in enumerate(Am @ xm + Bm @ r)})
    d.update({f"mrac_K1[{j},{i}]": BtPe[j] * x[i] for j in range(2) for i in range(3)})
    d.update({f"mrac_K2[{j},{k}]": -BtPe[j] * r[k] for j in range(2) for k in range(3)})
    return np.array([d[label] for label in labels])


def test_loop_rhs_equals_hand_written_rhs(rng):
    scenario = twr.paper_scenario()
    loop, x0 = twr.build_loop(scenario)
    assert loop.input_labels == ["u_b", "r_b", "r[0]", "r[1]", "r[2]"]
    P = np.diag([5.0, 2.5, 0.1])              # Lyapunov matrix of the paper, by hand
    for _ in range(5):
        z = rng.normal(size=loop.nstates) * 2
        ub, rb = rng.uniform(0.5, 3), rng.uniform(-1, 1)
        r = rng.normal(size=3)
        np.testing.assert_allclose(
            loop.dynamics(0.0, z, np.concatenate([[ub, rb], r])),
            hand_written_rhs(z, ub, rb, r, P, loop.state_labels), rtol=1e-12, atol=1e-12)


def test_initial_state_follows_the_scenario():
    scenario = twr.paper_scenario()
    loop, x0 = twr.build_loop(scenario)
    s = dict(zip(loop.state_labels, x0))
    assert (s["robot_a_x_a"], s["robot_a_y_a"], s["robot_a_psi_a"]) == (0.2, 3.0, np.pi / 2)
    assert (s["robot_b_x_b"], s["robot_b_y_b"], s["robot_b_psi_b"]) == (0.0, 2.0, 0.0)
    assert s["mrac_K1[0,0]"] == 1.0 and s["mrac_K1[1,1]"] == 1.0 and s["mrac_K1[1,2]"] == 0.0
    assert s["refmodel_xm[0]"] == 0.0


@pytest.fixture(scope="module")
def paper_response():
    return twr.simulate(twr.paper_scenario())


def test_paper_response_signals(paper_response):
    assert paper_response.output_labels == [
        "x_a", "y_a", "psi_a", "x_b", "y_b", "psi_b", "x_e", "y_e", "psi_e",
        "u_a", "r_a", "u[0]", "u[1]"]
    assert "mrac_K1[0,0]" in paper_response.state_labels
    assert "mrac_K2[1,2]" in paper_response.state_labels
    assert paper_response.time[-1] == pytest.approx(30.0)


def test_reference_robot_drives_the_circle_of_radius_4(paper_response):
    xb = twr.metrics.signal(paper_response, "x_b")
    yb = twr.metrics.signal(paper_response, "y_b")
    np.testing.assert_allclose(np.hypot(xb, yb - 6.0), 4.0, atol=1e-5)


def test_robot_a_reaches_and_follows_the_circle(paper_response):
    t = paper_response.time
    err = twr.metrics.position_error(paper_response)
    assert err[0] == pytest.approx(np.hypot(0.2, 1.0))
    window_20_25 = err[(t >= 20) & (t < 25)].max()
    window_25_30 = err[t >= 25].max()
    assert err[t >= 20].max() < 0.05
    assert window_25_30 < window_20_25          # still falling
    assert abs(twr.metrics.heading_error(paper_response)[-1]) < 0.01


def test_velocity_command_is_what_robot_a_followed(paper_response):
    # Robot A's heading rate equals the commanded r_a (finite difference).
    t = paper_response.time
    psi_a = twr.metrics.signal(paper_response, "psi_a")
    r_a = twr.metrics.signal(paper_response, "r_a")
    np.testing.assert_allclose(np.gradient(psi_a, t)[5:-5], r_a[5:-5], atol=2e-2)


def test_reference_input_is_zero_so_K2_stays_at_its_initial_value(paper_response):
    K1, K2 = mc.gain_trajectories(paper_response)
    np.testing.assert_array_equal(K2[:, :, -1], np.eye(2, 3))
    assert not np.allclose(K1[:, :, -1], np.eye(2, 3))


def test_linear_plant_mrac_from_the_initial_error():
    scenario = twr.paper_scenario().replace(horizon=2.0)
    with pytest.warns(UserWarning, match="row 2"):     # unmatched (docs/paper_reading.md)
        resp = twr.simulate_linear(scenario)
    assert resp.output_labels[:3] == ["x[0]", "x[1]", "x[2]"]
    e0 = scenario.initial_error()
    np.testing.assert_allclose(resp.outputs[:3, 0], e0)
    # Eq. 13 by hand at t = 0: A heads north (psi_a = pi/2), B is 1 m south
    # and 0.2 m west of A, i.e. 1 m behind it (x_e = -1) and 0.2 m to its left.
    np.testing.assert_allclose(e0, [-1.0, 0.2, -np.pi / 2], atol=1e-12)


def test_scenario_fields_are_checked():
    with pytest.raises(ValueError, match="Am: not Hurwitz"):
        twr.simulate(twr.paper_scenario().replace(Am=np.diag([-1.0, 1.0, -1.0])))
    with pytest.raises(ValueError, match="posture_a: expected 3 entries"):
        twr.simulate(twr.paper_scenario().replace(posture_a=(0, 0)))
    with pytest.raises(ValueError, match="horizon: must be"):
        twr.simulate(twr.paper_scenario(), horizon=-1.0)
    with pytest.raises(TypeError, match="u_b: expected a number or a function"):
        twr.simulate(twr.paper_scenario().replace(u_b="fast"))
    with pytest.raises(ValueError, match="controller: unknown name 'pid'"):
        twr.simulate(twr.paper_scenario(), controller="pid")
    with pytest.raises(ValueError, match="K1_0: expected shape 2x3"):
        twr.simulate(twr.paper_scenario().replace(K1_0=np.eye(3)))


def test_linear_plant_mrac_equals_a_hand_written_ode():
    from scipy.integrate import solve_ivp
    scenario = twr.paper_scenario().replace(horizon=5.0)
    with pytest.warns(UserWarning, match="row 2"):
        resp = twr.simulate_linear(scenario, rtol=1e-10, atol=1e-12)
    # eq. 19 at (u_b, r_a) = (2, 0.5), the reference model, eqs. 39, 41, r = 0
    A = np.array([[0, 0.5, 0], [-0.5, 0, 2.0], [0, 0, 0]])
    B = np.array([[1.0, 0], [0, 0], [0, 1.0]])
    Am, P = np.diag([-10.0, -2.0, -50.0]), np.diag([5.0, 2.5, 0.1])

    def rhs(t, z):
        x, xm, K1 = z[:3], z[3:6], z[6:12].reshape(2, 3)
        u = -K1 @ x
        return np.concatenate([A @ x + B @ u, Am @ xm,
                               np.outer(B.T @ P @ (x - xm), x).ravel(), np.zeros(6)])

    z0 = np.concatenate([scenario.initial_error(), np.zeros(3),
                         np.eye(2, 3).ravel(), np.eye(2, 3).ravel()])
    sol = solve_ivp(rhs, (0, 5), z0, t_eval=resp.time, rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(resp.outputs[:3], sol.y[:3], atol=1e-7)
    K1, _ = mc.gain_trajectories(resp)
    np.testing.assert_allclose(K1.reshape(6, -1), sol.y[6:12], atol=1e-7)
