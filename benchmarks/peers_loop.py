"""The paper's loop for the peers' solvers, written from the equations.

Independent of the package's kernels (only the scenario's numbers are
read from `twr.paper_scenario`): robots A and B (eqs. 3-8), the posture
error in A's body frame (eq. 13), u = -K1 x + K2 r (eq. 22),
K1' = (B^T B)^-1 B^T P e x^T and K2' = -(B^T B)^-1 B^T P e r^T with
e = x - x_m (eqs. 25, 39-43), x_m' = Am x_m + Bm r (eq. 21), P from
Am^T P + P Am = -Q (eq. 32, here with scipy), constant u_b, r_b, the
paper's unit learning rates.

One function, `make_fill`, holds the right-hand side. It only indexes,
adds and multiplies, and takes ``cos`` and ``sin`` from its caller, so
the same text runs on one run's state (jax.numpy under ``jax.vmap``,
numba for numbalsoda) and on a stacked state whose rows hold all runs
(numpy, scipy's ``solve_ivp``).

The state of a run, in this file's own order (`LABELS` names each entry
as the package names it, so results are compared by name):
``x_a, y_a, psi_a, x_b, y_b, psi_b, K1 (2x3, row-major), K2 (2x3),
x_m (3)``.
"""

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

__all__ = ["LABELS", "N_STATES", "make_fill", "loop_parameters",
           "initial_states", "posture_error", "perturbed_postures"]

#: The package's names of this file's state entries, in this file's order.
LABELS = (["robot_a_x_a", "robot_a_y_a", "robot_a_psi_a",
           "robot_b_x_b", "robot_b_y_b", "robot_b_psi_b"]
          + [f"mrac_K1[{j},{i}]" for j in range(2) for i in range(3)]
          + [f"mrac_K2[{j},{k}]" for j in range(2) for k in range(3)]
          + [f"refmodel_xm[{i}]" for i in range(3)])
N_STATES = len(LABELS)

# Offsets into the parameter vector of `loop_parameters`.
_BPP, _AM, _BMR, _R = 2, 8, 17, 20


def make_fill(cos, sin):
    """Return ``fill(z, p, out)``, the loop's right-hand side.

    ``z[i]`` is state entry i (a number, or a row with one entry per
    run), ``p`` the vector of `loop_parameters`; ``out[i]`` receives the
    derivative of entry i. ``cos`` and ``sin`` are the array library's.
    """
    def fill(z, p, out):
        u_b, r_b = p[0], p[1]
        c, s = cos(z[2]), sin(z[2])
        dx, dy = z[3] - z[0], z[4] - z[1]
        # posture error in A's body frame (eq. 13)
        x = (c * dx + s * dy, -s * dx + c * dy, z[5] - z[2])
        for j in range(2):
            # the control u = -K1 x + K2 r (eq. 22), robot A's commands
            u_j = (-(z[6 + 3 * j] * x[0] + z[7 + 3 * j] * x[1]
                     + z[8 + 3 * j] * x[2])
                   + z[12 + 3 * j] * p[_R] + z[13 + 3 * j] * p[_R + 1]
                   + z[14 + 3 * j] * p[_R + 2])
            # (B^T B)^-1 B^T P e, e = x - x_m
            s_j = (p[_BPP + 3 * j] * (x[0] - z[18])
                   + p[_BPP + 3 * j + 1] * (x[1] - z[19])
                   + p[_BPP + 3 * j + 2] * (x[2] - z[20]))
            for i in range(3):
                out[6 + 3 * j + i] = s_j * x[i]
                out[12 + 3 * j + i] = -s_j * p[_R + i]
            if j == 0:
                u_a = u_b - u_j
            else:
                r_a = r_b - u_j
        out[0] = u_a * c
        out[1] = u_a * s
        out[2] = r_a
        out[3] = u_b * cos(z[5])
        out[4] = u_b * sin(z[5])
        out[5] = r_b
        for i in range(3):
            out[18 + i] = (p[_AM + 3 * i] * z[18] + p[_AM + 3 * i + 1] * z[19]
                           + p[_AM + 3 * i + 2] * z[20] + p[_BMR + i])
    return fill


def _paper_only(scenario):
    checks = {"u_b and r_b constant": not (callable(scenario.u_b)
                                           or callable(scenario.r_b)),
              "three reference inputs": np.size(scenario.r) == 3,
              "unit learning rates": (scenario.gamma_x is None
                                      and scenario.gamma_r is None),
              "the paper's law": not scenario.law_options,
              "the kinematic robot": (scenario.robot is None
                                      and scenario.limits is None
                                      and scenario.inner_loop is None)}
    missing = [what for what, ok in checks.items() if not ok]
    if missing:
        raise ValueError(f"scenario: the peers' loop needs {', '.join(missing)}")


def loop_parameters(scenario):
    """Return the parameter vector of `make_fill` for a paper-like scenario.

    ``[u_b, r_b, (B^T B)^-1 B^T P (2x3), Am (3x3), Bm r (3), r (3)]``,
    with P from the Lyapunov equation Am^T P + P Am = -Q.
    """
    _paper_only(scenario)
    Am = np.asarray(scenario.Am, dtype=float)
    P = solve_continuous_lyapunov(Am.T, -np.asarray(scenario.Q, dtype=float))
    B = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    bpp = np.linalg.solve(B.T @ B, B.T @ P)
    r = np.asarray(scenario.r, dtype=float)
    return np.concatenate([[float(scenario.u_b), float(scenario.r_b)],
                           bpp.ravel(), Am.ravel(),
                           np.asarray(scenario.Bm, dtype=float) @ r, r])


def perturbed_postures(scenario, n, seed=0, spread=(0.5, 0.5, 0.5)):
    """Return n initial postures of robot A around the scenario's.

    Uniform offsets in +-spread (m, m, rad), drawn from a seeded
    generator; the first run keeps the scenario's own posture.
    """
    rng = np.random.default_rng(seed)
    offsets = rng.uniform(-1.0, 1.0, size=(n, 3)) * np.asarray(spread)
    offsets[0] = 0.0
    return np.asarray(scenario.posture_a, dtype=float) + offsets


def initial_states(scenario, postures_a):
    """Return the (n, N_STATES) initial states for robot A's postures."""
    postures_a = np.atleast_2d(postures_a)
    rest = np.concatenate([np.asarray(scenario.posture_b, dtype=float),
                           np.asarray(scenario.K1_0, dtype=float).ravel(),
                           np.asarray(scenario.K2_0, dtype=float).ravel(),
                           np.asarray(scenario.xm0, dtype=float)])
    return np.hstack([postures_a, np.tile(rest, (len(postures_a), 1))])


def posture_error(states):
    """Return (x_e, y_e, psi_e) of states (..., N_STATES) in this order."""
    xa, ya, pa, xb, yb, pb = np.moveaxis(states[..., :6], -1, 0)
    c, s = np.cos(pa), np.sin(pa)
    return np.stack([c * (xb - xa) + s * (yb - ya),
                     -s * (xb - xa) + c * (yb - ya), pb - pa], axis=-1)
