"""The fast paths against equations written here, independently.

The agreement tests compare the fast paths with the interconnected loop;
both evaluate the same kernel functions, so a wrong coefficient in a
shared equation would pass them. These tests catch it: the reference is
the paper's loop written out by hand from the equations (eqs. 3-8, 13,
21, 22, 39-43) and a realistic robot's slip and lag in closed form.
"""

import numpy as np
from scipy.integrate import solve_ivp

from mrac_control import twr
from mrac_control.twr.models.robot import ROBOT_OUTPUTS

PAPER = twr.paper_scenario()


def paper_rhs(sc):
    """The paper's loop, by hand (state order of twr.build_loop)."""
    P = sc.lyapunov_matrix()
    B = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    S = np.linalg.solve(B.T @ B, B.T) @ P
    ub, rb, r = sc.u_b, sc.r_b, np.asarray(sc.r, dtype=float)

    def rhs(t, z):
        xb, yb, pb, xa, ya, pa = z[:6]
        K1, K2, xm = z[6:12].reshape(2, 3), z[12:18].reshape(2, 3), z[18:]
        c, s = np.cos(pa), np.sin(pa)
        x = np.array([c * (xb - xa) + s * (yb - ya),
                      -s * (xb - xa) + c * (yb - ya), pb - pa])
        u = -K1 @ x + K2 @ r
        ua, ra = ub - u[0], rb - u[1]
        sv = S @ (x - xm)
        return np.concatenate([
            [ub * np.cos(pb), ub * np.sin(pb), rb, ua * c, ua * s, ra],
            np.outer(sv, x).ravel(), -np.outer(sv, r).ravel(),
            sc.Am @ xm + sc.Bm @ r])
    return rhs


def test_batch_and_fused_follow_the_hand_written_paper_loop():
    sc = PAPER.replace(posture_a=(0.5, 2.0, 1.0))
    grid = twr.time_points(sc, 5.0)
    x0 = np.concatenate([sc.posture_b, sc.posture_a, np.eye(2, 3).ravel(),
                         np.eye(2, 3).ravel(), np.zeros(3)])
    want = solve_ivp(paper_rhs(sc), (0, 5.0), x0, t_eval=grid, rtol=1e-11,
                     atol=1e-13).y
    batch = twr.batch.simulate_batch(sc, horizon=5.0)
    np.testing.assert_allclose(batch.states[0], want, atol=2e-6)
    fused = twr.batch.simulate_fused(sc, horizon=5.0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(fused.states, want, atol=2e-6)


def test_realistic_robot_in_closed_form_on_both_paths():
    """Slip and lag together, open loop: a constant command (u, r) to a
    robot with lag tau and slip kappa gives velocities
    v(t) = kappa v_c (1 - exp(-t / tau)) and a heading
    psi(t) = kappa_r r_c (t - tau (1 - exp(-t / tau)))."""
    tau, kappa = (0.3, 0.2), (0.8, 0.6)
    robot = twr.realistic_robot(twr.RobotOptions(time_constant=tau,
                                                 slip=kappa))
    loop = twr.tracking_loop(twr.lqr_law(1.0, 0.0), robot_a=robot,
                             extra_outputs=ROBOT_OUTPUTS)
    from mrac_control.engine.codegen import LoopCode
    code = LoopCode(loop)
    t = 1.7
    uc, rc = 1.5, 0.4
    lag = [1 - np.exp(-t / tau_i) for tau_i in tau]
    psi = kappa[1] * rc * (t - tau[1] * lag[1])
    # the robot's own block and the generated loop share robot_update;
    # check the block against the closed form by integrating it alone
    sol = solve_ivp(lambda s, x: robot.dynamics(s, x, [uc, rc]), (0, t),
                    np.zeros(5), rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(sol.y[3:, -1], [uc * lag[0], rc * lag[1]],
                               rtol=1e-8)
    np.testing.assert_allclose(sol.y[2, -1], psi, rtol=1e-8)
    y = robot.output(t, sol.y[:, -1], [uc, rc])
    np.testing.assert_allclose(y[6:8], [kappa[0] * uc * lag[0],
                                        kappa[1] * rc * lag[1]], rtol=1e-8)
    # the generated rhs has the robot's block inside: its derivative of
    # robot A's states at that state is the closed form's
    theta = code.theta({}, 10.0)
    z = np.zeros(loop.nstates)
    z[3:8] = sol.y[:, -1]
    module = code.module(False)
    dz = np.zeros(loop.nstates)
    module.rhs(t, z, np.array([uc, 0.0]), theta, dz, np.zeros(module.NSIG))
    vel = kappa[0] * sol.y[3, -1]
    np.testing.assert_allclose(dz[3:6], [vel * np.cos(sol.y[2, -1]),
                                         vel * np.sin(sol.y[2, -1]),
                                         kappa[1] * sol.y[4, -1]], rtol=1e-10)
