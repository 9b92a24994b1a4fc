#!/usr/bin/env python
"""Where the generated loop spends its time (CPU per call, numba).

Prints, for the paper's loop: the CPU time of one generated right-hand
side, of one right-hand-side evaluation inside the compiled integrator,
and of the adaptive law's kernel against the same law written with its
sizes as literals (what specialising the generated code would buy).

Usage::

    python benchmarks/kernel_cost.py
"""

import time

import numba
import numpy as np

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.batch._runs import group_runs
from mrac_control.twr.batch.simulate import time_grid
from mrac_control.kernel.law_equations import LAW_LAYOUT, law_update

#: Where the paper's law (n = 3, m = 2, p = 3) keeps S and Gamma: read
#: off its declared vector once, frozen into `_literal_law` as literals.
_PAPER = LAW_LAYOUT.pack(S=np.zeros((2, 3)), gamma=np.eye(6), p=3, q=0)
S0 = int(_PAPER[LAW_LAYOUT.slots.S])
G0 = int(_PAPER[LAW_LAYOUT.slots.gamma])


def best(func, *args, n=200_000, repeat=5):
    """Best CPU time per call (us) of a compiled loop of n calls."""
    func(10, *args)
    out = []
    for _ in range(repeat):
        start = time.process_time()
        func(n, *args)
        out.append((time.process_time() - start) / n * 1e6)
    return min(out)


@numba.njit
def _literal_law(x, u, theta, dx):
    n, m, p, N = 3, 2, 3, 6
    e0, e1, e2 = u[0] - u[3], u[1] - u[4], u[2] - u[5]
    for j in range(m):
        s = (theta[S0 + j * n] * e0 + theta[S0 + j * n + 1] * e1
             + theta[S0 + j * n + 2] * e2)
        for c in range(N):
            acc = 0.0
            for k in range(N):
                acc += (u[k] if k < n else -u[2 * n + k - n]) \
                    * theta[G0 + k * N + c]
            dx[j * n + c if c < n else m * n + j * p + c - n] = s * acc


def main():
    sc = twr.paper_scenario()
    grid = time_grid([sc], 20.0, None)
    group = group_runs([sc] * 50, ["mrac"] * 50, grid)[0]
    module = group.code.module(True)
    rhs = module.rhs

    @numba.njit
    def loop_rhs(n, z, uin, theta, dz, sig):
        for _ in range(n):
            z[0] += 1e-12
            rhs(0.0, z, uin, theta, dz, sig)

    z, uin = group.z0[0].copy(), group.table[0][:, 0].copy()
    cost = best(loop_rhs, z, uin, group.theta[0].copy(), np.zeros(z.size),
                np.zeros(module.NSIG))
    print(f"generated rhs: {cost:.3f} us")
    M = len(group.runs)
    out = np.empty((M, z.size, grid.size))
    status, which, nfev = (np.zeros(M, np.int64) for _ in range(3))
    args = (group.z0, group.theta, group.table, grid, 1e-9, 1e-11, np.inf,
            np.zeros(0, np.int64), np.zeros((M, 0)), 10 ** 9, out, status,
            np.zeros(M), which, nfev)
    module.integrate_serial(*args)
    start = time.process_time()
    module.integrate_serial(*args)
    per_eval = (time.process_time() - start) / nfev.sum() * 1e6
    print(f"inside the integrator: {per_eval:.3f} us per evaluation, "
          f"{nfev[0]} evaluations per 20-s run")

    law = mc.adaptive_law(twr.twr_input_matrix(), np.diag([5, 2.5, 0.1]))
    theta = law.updfcn.theta(law.params)
    @numba.njit
    def loop_law(n, x, u, th, dx):
        for _ in range(n):
            u[0] += 1e-12
            law_update(0.0, x, u, th, dx)

    @numba.njit
    def loop_literal(n, x, u, th, dx):
        for _ in range(n):
            u[0] += 1e-12
            _literal_law(x, u, th, dx)

    for name, loop in (("law kernel", loop_law),
                       ("the same law, literal sizes", loop_literal)):
        cost = best(loop, np.ones(12), np.arange(9.0), theta, np.zeros(12))
        print(f"{name}: {cost:.3f} us")


if __name__ == "__main__":
    main()
