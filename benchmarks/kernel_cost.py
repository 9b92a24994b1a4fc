#!/usr/bin/env python
"""Where the generated loop spends its time (CPU per call, numba).

Prints, for the paper's loop and the realistic loop (`run.realistic_base`:
figure eight, wheel limit, lag, slip, noise): the CPU time of one
generated right-hand side, general and specialised on the runs'
structure, against a hand-written numba right-hand side of the same ODE
(`handwritten.make_fill` of `peers_loop` for the paper's loop,
`handwritten.make_realistic_rhs` for the realistic one), measured in
turns in this process, with the largest difference between their
derivatives; then the adaptive law's kernel against the same law with
its sizes as literals. ``--integrator`` adds the cost per evaluation
inside the compiled integrator (compiles it: about a minute).

Usage::

    python benchmarks/kernel_cost.py [--integrator]
"""

import argparse
import math
import time

import numba
import numpy as np

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.batch._runs import group_runs
from mrac_control.twr.batch.simulate import time_grid
from mrac_control.kernel.law_equations import LAW_LAYOUT, law_update
from mrac_control.twr.models.robot import ROBOT_LAYOUT

import handwritten
import peers_loop
from run import realistic_base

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


def _group(scenario, horizon):
    grid = time_grid([scenario], horizon, None)
    return group_runs([scenario] * 2, ["mrac"] * 2, grid)[0], grid


def _handwritten(label, scenario, group, z):
    """The hand-written rhs as ``(func, args)``, and a derivative check.

    The check returns the largest difference between its derivative and
    the generated one at state `z`, by state name.
    """
    if label == "paper":
        fill = numba.njit(peers_loop.make_fill(math.cos, math.sin))
        order = [group.code.state_labels.index(name)
                 for name in peers_loop.LABELS]

        @numba.njit
        def loop(n, z, p, dz):
            for _ in range(n):
                z[0] += 1e-12
                fill(z, p, dz)

        z = z[order].copy()
        args = (z, peers_loop.loop_parameters(scenario), np.zeros(z.size))
        dz = np.zeros(z.size)
        fill(z, args[1], dz)
        return loop, args, (dz, order)
    part = group.theta[0]
    robot = ROBOT_LAYOUT.unpack(part[int(part[1]):int(part[2])])
    numbers, table = handwritten.realistic_parameters(
        scenario, robot["noise_table"])
    rhs = handwritten.make_realistic_rhs(numba.njit)

    @numba.njit
    def loop(n, z, uin, p, table, dz):
        for _ in range(n):
            z[0] += 1e-12
            rhs(0.37, z, uin, p, table, dz)

    z, uin = z.copy(), group.table[0][:, 0].copy()
    dz = np.zeros(z.size)
    rhs(0.37, z, uin, numbers, table, dz)
    return loop, (z, uin, numbers, table, np.zeros(z.size)), (
        dz, list(range(z.size)))


def _timing_loop(rhs):
    @numba.njit
    def loop(n, z, uin, theta, dz, sig):
        for _ in range(n):
            z[0] += 1e-12
            rhs(0.37, z, uin, theta, dz, sig)
    return loop


def rhs_costs(label, scenario, horizon):
    """Print the generated and the hand-written rhs's cost per call."""
    group, _ = _group(scenario, horizon)
    state = group.z0[0] + np.random.default_rng(1).normal(
        0.0, 0.3, group.z0.shape[1])      # gains away from 0 too
    loops = {}
    for name, rows in (("general", None), ("specialised", group.theta)):
        module = group.code.module(True, rows)
        rhs = module.rhs
        loop = _timing_loop(rhs)
        z, uin = state.copy(), group.table[0][:, 0].copy()
        dz = np.zeros(z.size)
        loops[name] = (loop, (z, uin, group.theta[0].copy(), dz,
                              np.zeros(module.NSIG)))
        rhs(0.37, z.copy(), uin, group.theta[0].copy(), dz,
            np.zeros(module.NSIG))
        generated = dz.copy()
    loop, args, (dz, order) = _handwritten(label, scenario, group, state)
    loops["hand-written"] = (loop, args)
    diff = np.max(np.abs(generated[order] - dz) / (1.0 + np.abs(dz)))
    costs = {name: [] for name in loops}
    for _ in range(3):                   # in turns: the load is shared
        for name, (loop, args) in loops.items():
            costs[name].append(best(loop, *args, repeat=2))
    hand = min(costs["hand-written"])
    for name, values in costs.items():
        print(f"{label} loop, {name} rhs: {min(values):.3f} us "
              f"({min(values) / hand:.2f}x the hand-written)")
    print(f"{label} loop: largest relative derivative difference, generated "
          f"against hand-written: {diff:.1e} (at a perturbed state, t = 0.37)")


def integrator_cost(scenario):
    """Print the cost per evaluation inside the compiled integrator."""
    grid = time_grid([scenario], 20.0, None)
    group = group_runs([scenario] * 50, ["mrac"] * 50, grid)[0]
    for name, rows in (("general", None), ("specialised", group.theta)):
        module = group.code.module(True, rows)
        M = len(group.runs)
        out = np.empty((M, group.z0.shape[1], grid.size))
        status, which, nfev = (np.zeros(M, np.int64) for _ in range(3))
        args = (group.z0, group.theta, group.table, grid, 1e-9, 1e-11,
                np.inf, np.zeros(0, np.int64), np.zeros((M, 0)), 10 ** 9,
                out, status, np.zeros(M), which, nfev)
        module.integrate_serial(*args)
        start = time.process_time()
        module.integrate_serial(*args)
        per_eval = (time.process_time() - start) / nfev.sum() * 1e6
        print(f"inside the integrator ({name}): {per_eval:.3f} us per "
              f"evaluation, {nfev[0]} evaluations per 20-s run")


def main(argv=None):
    args = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    args.add_argument("--integrator", action="store_true",
                      help="also the cost per evaluation in the integrator")
    opts = args.parse_args(argv)
    rhs_costs("paper", twr.paper_scenario(), 20.0)
    rhs_costs("realistic", realistic_base(), 30.0)
    if opts.integrator:
        integrator_cost(twr.paper_scenario())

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
