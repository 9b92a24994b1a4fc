"""Benchmark (b): the paper's loop as a hand-written numpy rhs.

Written from the equations of docs/paper_reading.md, independently of
the package's kernels: robots (eqs. 3-8), posture error (eq. 13), u = -K1 x + K2 r
(eq. 22), K1' = (B^T B)^-1 B^T P e x^T, K2' = -(B^T B)^-1 B^T P e r^T
(eqs. 39-43) and x_m' = Am x_m + Bm r (eq. 21), for constant u_b, r_b.
The state order is that of `mrac_control.twr.build_loop`.
"""

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["paper_rhs", "solve_paper"]


def paper_rhs(scenario):
    """Return rhs(t, z) of the paper's loop for a (checked) scenario."""
    from mrac_control.blocks.refmodel import lyapunov_matrix

    P = lyapunov_matrix(scenario.Am, scenario.Q)
    B = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    BpP = np.linalg.solve(B.T @ B, B.T) @ P
    Am, Bm = np.asarray(scenario.Am), np.asarray(scenario.Bm)
    r = np.asarray(scenario.r, dtype=float)
    ub, rb = float(scenario.u_b), float(scenario.r_b)
    p = r.size
    dxm_r = Bm @ r

    def rhs(t, z):
        xb, yb, pb, xa, ya, pa = z[:6]
        K1 = z[6:12].reshape(2, 3)
        K2 = z[12:12 + 2 * p].reshape(2, p)
        xm = z[12 + 2 * p:]
        c, s = np.cos(pa), np.sin(pa)
        x = np.array([c * (xb - xa) + s * (yb - ya),
                      -s * (xb - xa) + c * (yb - ya), pb - pa])
        u = -K1 @ x + K2 @ r
        ua, ra = ub - u[0], rb - u[1]
        sv = BpP @ (x - xm)
        return np.concatenate([
            [ub * np.cos(pb), ub * np.sin(pb), rb, ua * c, ua * s, ra],
            np.outer(sv, x).ravel(), -np.outer(sv, r).ravel(),
            Am @ xm + dxm_r])

    return rhs


def solve_paper(scenario, x0, timepts, rtol, atol):
    """Integrate the hand-written rhs with solve_ivp (RK45)."""
    return solve_ivp(paper_rhs(scenario), (timepts[0], timepts[-1]), x0,
                     t_eval=timepts, method="RK45", rtol=rtol, atol=atol)
