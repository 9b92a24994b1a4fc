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


# --- numba right-hand sides, for the cost per evaluation (kernel_cost.py) --

def realistic_parameters(scenario, noise_table):
    """Return the numbers of `realistic_rhs` for a realistic scenario.

    ``[S (2x3), Am (3x3), Bm (3x3), R, b, limit, 1/tau_u, 1/tau_r,
    kappa_u, kappa_r, noise spacing]`` from the scenario's options;
    `noise_table` (3, count) holds the noise samples (data, not an
    equation: the ones the package draws for the run).
    """
    from mrac_control.blocks.refmodel import lyapunov_matrix

    opts = scenario.robot.check()
    P = lyapunov_matrix(scenario.Am, scenario.Q)
    B = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    S = np.linalg.solve(B.T @ B, B.T) @ P
    numbers = np.concatenate([
        S.ravel(), np.asarray(scenario.Am, float).ravel(),
        np.asarray(scenario.Bm, float).ravel(),
        [opts.wheel_radius, opts.track_width, opts.max_wheel_speed,
         1.0 / opts.time_constant[0], 1.0 / opts.time_constant[1],
         opts.slip[0], opts.slip[1], opts.spacing()]])
    return numbers, np.ascontiguousarray(noise_table, dtype=float)


def make_realistic_rhs(njit):
    """Return rhs(t, z, uin, p, noise, dz) of the realistic loop, compiled.

    Written from the equations (robot B eqs. 3-5; robot A: wheel speeds
    (u +- b r / 2) / R scaled into +-limit, back to body speeds, a
    first-order lag, slip gains, eqs. 3-5 on the lagged speeds; the
    measurement: the posture plus Catmull-Rom interpolated noise; the
    posture error eq. 13; the law with unit learning rates; the
    reference model), in the state order of `twr.build_loop`: robot B
    (3), robot A (3 + 2 lagged speeds), K1, K2 (row-major), x_m.
    `uin` is (u_b, r_b, r) at t.
    """
    @njit
    def noise(t, table, i, h):
        k = int(np.floor(t / h))
        if h * k > t:
            k -= 1
        elif h * (k + 1) <= t:
            k += 1
        y0, y1 = table[i, k], table[i, k + 1]
        before = table[i, k - 1] if k > 0 else 2.0 * y0 - y1
        m0 = (y1 - before) / (2.0 * h)
        m1 = (table[i, k + 2] - y0) / (2.0 * h)
        s = (t - h * k) / h
        s2, s3 = s * s, s * s * s
        return ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * m0
                + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * m1)

    @njit
    def rhs(t, z, uin, p, table, dz):
        ub, rb = uin[0], uin[1]
        dz[0] = ub * np.cos(z[2])
        dz[1] = ub * np.sin(z[2])
        dz[2] = rb
        h = p[31]
        xa = z[3] + noise(t, table, 0, h)
        ya = z[4] + noise(t, table, 1, h)
        pa = z[5] + noise(t, table, 2, h)
        c, s = np.cos(pa), np.sin(pa)
        ex, ey = z[0] - xa, z[1] - ya
        x0, x1, x2 = c * ex + s * ey, -s * ex + c * ey, z[2] - pa
        r0, r1, r2 = uin[2], uin[3], uin[4]
        e0, e1, e2 = x0 - z[20], x1 - z[21], x2 - z[22]
        ua, ra = ub, rb
        for j in range(2):
            k = 8 + 3 * j
            uj = (-(z[k] * x0 + z[k + 1] * x1 + z[k + 2] * x2)
                  + z[k + 6] * r0 + z[k + 7] * r1 + z[k + 8] * r2)
            sj = p[3 * j] * e0 + p[3 * j + 1] * e1 + p[3 * j + 2] * e2
            dz[k], dz[k + 1], dz[k + 2] = sj * x0, sj * x1, sj * x2
            dz[k + 6], dz[k + 7], dz[k + 8] = -sj * r0, -sj * r1, -sj * r2
            if j == 0:
                ua = ub - uj
            else:
                ra = rb - uj
        R, b, limit = p[24], p[25], p[26]
        wr, wl = (ua + 0.5 * b * ra) / R, (ua - 0.5 * b * ra) / R
        f = max(1.0, max(abs(wr), abs(wl)) / limit)
        wr, wl = wr / f, wl / f
        us, rs = 0.5 * R * (wr + wl), R * (wr - wl) / b
        dz[6] = p[27] * (us - z[6])
        dz[7] = p[28] * (rs - z[7])
        ut, rt = p[29] * z[6], p[30] * z[7]
        dz[3] = ut * np.cos(z[5])
        dz[4] = ut * np.sin(z[5])
        dz[5] = rt
        for i in range(3):
            dz[20 + i] = (p[6 + 3 * i] * z[20] + p[7 + 3 * i] * z[21]
                          + p[8 + 3 * i] * z[22] + p[15 + 3 * i] * r0
                          + p[16 + 3 * i] * r1 + p[17 + 3 * i] * r2)

    return rhs
