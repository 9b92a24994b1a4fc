#!/usr/bin/env python
"""Lockstep experiment: many runs of the paper loop under one step size.

The package's batch integrates every run with its own adaptive
Dormand-Prince 5(4) step (`twr.batch.simulate_batch`, numba threads over
the runs). Here the same runs are stepped *in lockstep*: one time, one
step size and one accept/reject decision for all N runs, the states in
a structure-of-arrays layout ``Y[i, r]`` (state i, run r; the run index
innermost, contiguous), so that the integrator's arithmetic -- the
stages' combinations, the error norm, the dense output -- runs as loops
over runs that LLVM can vectorise (``@njit(fastmath=False)``).

The step-size control is that of `scipy.integrate.RK45` (the package's
integrator: the same tableau, initial step, controller and quartic dense
output) with one change: the error norm of a step is the *largest* of
the runs' own RMS norms, so every run meets its tolerance at least as
strictly as alone, and the step is as small as the hardest run needs.

Right-hand sides:

(a) **the package's rhs, run by run** -- the compiled ``rhs`` of the
    loop module `simulate_batch` runs (``LoopCode.module``, general or
    specialised on the runs' structure), called for each run inside the
    SoA loop: the run's column is copied into a contiguous vector, its
    inputs interpolated (`mrac_control.sim.inputs.inputs_at`, as the
    package's integrator does), ``rhs`` called, the derivative copied
    back. No equation is copied; but a call per run and state vector is
    scalar code, so only the integrator's part is vectorised.
(b) **a right-hand side vectorised over runs** -- the package's rhs
    cannot take a row of runs (its kernels index one run's vectors and
    call ``math.cos``), so (b) uses `peers_loop.make_fill`, the paper
    loop written independently from the paper's equations for the
    peers' benchmark (no new copy of an equation), on whole rows:
    compiled by numba (array expressions over rows, each a loop over
    runs; also in two threads, each a lockstep over half the runs), and
    with numpy (the baseline). (b') is the same function on one run's
    column inside the loop over runs (scalar code).

To separate the lockstep from the rhs, the cheap rhs is also stepped run
by run: by the package's own integrator template
(`mrac_control.engine.dopri`, `per_run_integrator`) and by the lockstep
integrator one run at a time. "package stepping only" is the package's
compiled integrator on the built group (`integrate_group`), without
building the runs or the outputs.

Every path runs the same N runs: the paper scenario over T = 20 s, 2001
output points, robot A's start perturbed by a seeded draw as in
`peers.py` (run 0 is the paper's own), rtol 1e-9, atol 1e-11. The
accuracy of each is its final states' largest difference from the
package's per-run batch at rtol 1e-12, atol 1e-14 (the reference);
the speed is the best of a few calls, wall clock and the process's CPU
time, in one process, the paths called in turns (`run.interleaved`).
Some paths also run at a looser rtol, the lockstep's "equal accuracy"
(`EQUAL_ACCURACY_RTOL`). At N = 10000 the output grid is 21 points (one
a second) for every path (2001 points of 10000 runs are 3.4 GB a copy),
the paths compile at N = 2 first and run once.

Usage::

    python benchmarks/lockstep.py                 # N = 100, 1000, 10000
    python benchmarks/lockstep.py --n 100 1000    # fewer
    python benchmarks/lockstep.py --paths "(b')" --tag mine  # some paths
    python benchmarks/lockstep.py --smoke         # N = 2, T = 0.5 s

Writes ``results/<tag>.json`` and ``results/<tag>.md`` (default tag
``lockstep``; after each N; not in --smoke).
"""

import argparse
import hashlib
import importlib.util
import json
import math
import os
import pathlib
import sys
import tempfile
import time

import numpy as np
from numba import njit, prange

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from peers_loop import (LABELS, initial_states, loop_parameters,  # noqa: E402
                        make_fill, perturbed_postures)
from run import interleaved, machine  # noqa: E402

from mrac_control import twr  # noqa: E402
# the package integrator's method constants (tableau, step-size control)
from mrac_control.engine.dopri import (  # noqa: E402
    _A, _B, _C, _E, _EXPONENT, _MAX_FACTOR, _MIN_FACTOR, _P, _SAFETY)
from mrac_control.engine.runners import integrate_group  # noqa: E402
from mrac_control.sim.guards import DEFAULT_MAX_STEPS  # noqa: E402
from mrac_control.sim.inputs import inputs_at  # noqa: E402
from mrac_control.twr.batch._runs import group_runs  # noqa: E402
from mrac_control.sim.engines import BATCH_ATOL, BATCH_RTOL  # noqa: E402

__all__ = ["make_lockstep", "package_stage", "rows_stage", "column_stage",
           "make_parallel", "per_run_integrator", "numpy_lockstep",
           "measure", "markdown", "main"]

RTOL, ATOL = BATCH_RTOL, BATCH_ATOL
#: The reference's tolerances.
TIGHT = (1e-12, 1e-14)
#: The lockstep's rtol (atol = rtol / 100) whose largest final error from
#: the reference, over the 1000 runs, matches the per-run batch's at
#: rtol 1e-9 (3.5e-8; the lockstep gives 1.2e-9 at 1e-9, 1.8e-8 at 1e-8,
#: 4.2e-8 at 2e-8, measured once).
EQUAL_ACCURACY_RTOL = 1.5e-8

# --- the lockstep integrator --------------------------------------------

def make_lockstep(stage):
    """Return the compiled lockstep integrator over `stage`.

    ``stage(t, Y, F, ctx)`` writes the derivatives of all runs,
    ``F[i, r]``, at the states ``Y[i, r]`` (both ``(n, N)``); `ctx` is
    whatever it needs (a tuple). The integrator,
    ``lockstep(y0, t_eval, rtol, atol, ctx, out)``, writes the states at
    the output times into ``out[k, i, r]`` and returns (accepted steps,
    rejected steps, right-hand-side evaluations per run).
    """
    A, B, C, E, P = _A, _B, _C, _E, _P
    expo, safety = _EXPONENT, _SAFETY
    min_factor, max_factor = _MIN_FACTOR, _MAX_FACTOR

    @njit(fastmath=False, error_model="numpy")
    def run_norms(K, h, y, y_new, rtol, atol, acc):
        # each run's RMS error norm of the step; returns the largest
        n, N = y.shape
        for r in range(N):
            acc[r] = 0.0
        for i in range(n):
            for r in range(N):
                e = (K[0, i, r] * E[0] + K[1, i, r] * E[1]
                     + K[2, i, r] * E[2] + K[3, i, r] * E[3]
                     + K[4, i, r] * E[4] + K[5, i, r] * E[5]
                     + K[6, i, r] * E[6]) * h
                sc = atol + max(abs(y[i, r]), abs(y_new[i, r])) * rtol
                acc[r] += (e / sc) ** 2
        worst = 0.0
        for r in range(N):
            v = np.sqrt(acc[r] / n)
            if not v <= worst:          # NaN wins
                worst = v
        return worst

    @njit(fastmath=False, error_model="numpy")
    def initial_step(t0, y, f, tf, rtol, atol, ctx, ytmp, f1):
        # scipy's select_initial_step per run; the smallest of them
        n, N = y.shape
        h0s = np.empty(N)
        for r in range(N):
            d0 = d1 = 0.0
            for i in range(n):
                sc = atol + abs(y[i, r]) * rtol
                d0 += (y[i, r] / sc) ** 2
                d1 += (f[i, r] / sc) ** 2
            d0, d1 = np.sqrt(d0 / n), np.sqrt(d1 / n)
            h0s[r] = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0s.min(), tf - t0)
        for i in range(n):
            for r in range(N):
                ytmp[i, r] = y[i, r] + h0 * f[i, r]
        stage(t0 + h0, ytmp, f1, ctx)
        h = min(100 * h0, tf - t0)
        for r in range(N):
            d1 = d2 = 0.0
            for i in range(n):
                sc = atol + abs(y[i, r]) * rtol
                d1 += (f[i, r] / sc) ** 2
                d2 += ((f1[i, r] - f[i, r]) / sc) ** 2
            d1, d2 = np.sqrt(d1 / n), np.sqrt(d2 / n) / h0
            if d1 <= 1e-15 and d2 <= 1e-15:
                h1 = max(1e-6, h0 * 1e-3)
            else:
                h1 = (0.01 / max(d1, d2)) ** (-expo)
            if h1 < h:
                h = h1
        return h

    @njit(fastmath=False, error_model="numpy")
    def lockstep(y0, t_eval, rtol, atol, ctx, out):
        n, N = y0.shape
        nt = t_eval.size
        K = np.empty((7, n, N))
        y = y0.copy()
        y_new = np.empty((n, N))
        ytmp = np.empty((n, N))
        acc = np.empty(N)
        w = np.empty(7)
        t0, tf = t_eval[0], t_eval[nt - 1]
        stage(t0, y, K[0], ctx)
        h_abs = initial_step(t0, y, K[0], tf, rtol, atol, ctx, ytmp, K[1])
        nfev = 2
        steps = rejects = 0
        k = 0
        while k < nt and t_eval[k] <= t0:
            out[k] = y
            k += 1
        t = t0
        while t < tf:
            min_step = 10 * abs(np.nextafter(t, np.inf) - t)
            if h_abs < min_step:
                h_abs = min_step
            rejected = False
            while True:
                if not h_abs >= min_step:
                    return steps, rejects, -nfev       # failed
                t_new = min(t + h_abs, tf)
                h = t_new - t
                h_abs = abs(h)
                for s in range(1, 6):
                    # sum_j K[j] A[s, j] in j's order, as the package's
                    # integrator; the run index innermost in every loop
                    for i in range(n):
                        for r in range(N):
                            ytmp[i, r] = K[0, i, r] * A[s, 0]
                    for j in range(1, s):
                        for i in range(n):
                            for r in range(N):
                                ytmp[i, r] += K[j, i, r] * A[s, j]
                    for i in range(n):
                        for r in range(N):
                            ytmp[i, r] = y[i, r] + ytmp[i, r] * h
                    stage(t + C[s] * h, ytmp, K[s], ctx)
                for i in range(n):
                    for r in range(N):
                        y_new[i, r] = y[i, r] + h * (
                            K[0, i, r] * B[0] + K[1, i, r] * B[1]
                            + K[2, i, r] * B[2] + K[3, i, r] * B[3]
                            + K[4, i, r] * B[4] + K[5, i, r] * B[5])
                stage(t_new, y_new, K[6], ctx)
                nfev += 6
                norm = run_norms(K, h, y, y_new, rtol, atol, acc)
                if norm < 1:
                    factor = (max_factor if norm == 0 else
                              min(max_factor, safety * norm ** expo))
                    if rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    break
                shrink = safety * norm ** expo
                if not shrink > min_factor:
                    shrink = min_factor
                h_abs *= shrink
                rejected = True
                rejects += 1
            while k < nt and t_eval[k] <= t_new:
                x = (t_eval[k] - t) / h
                p1 = x
                p2 = p1 * x
                p3 = p2 * x
                p4 = p3 * x
                for s in range(7):      # the stages' weights at t_eval[k]
                    w[s] = P[s, 0] * p1 + P[s, 1] * p2 + P[s, 2] * p3 \
                        + P[s, 3] * p4
                for i in range(n):
                    for r in range(N):
                        out[k, i, r] = y[i, r] + h * (
                            K[0, i, r] * w[0] + K[1, i, r] * w[1]
                            + K[2, i, r] * w[2] + K[3, i, r] * w[3]
                            + K[4, i, r] * w[4] + K[5, i, r] * w[5]
                            + K[6, i, r] * w[6])
                k += 1
            t = t_new
            for i in range(n):
                for r in range(N):
                    y[i, r] = y_new[i, r]
                    K[0, i, r] = K[6, i, r]
            steps += 1
        return steps, rejects, nfev

    return lockstep


def make_parallel(lockstep, chunks=2):
    """Return `lockstep` over `chunks` groups of runs in numba's threads.

    Each group (contiguous runs, private copies) is its own lockstep:
    its own step size. Same arguments; returns the evaluations per run
    (mean over the runs) as the last of three numbers.
    """
    @njit(parallel=True, fastmath=False, error_model="numpy")
    def run(y0, t_eval, rtol, atol, ctx, out):
        n, N = y0.shape
        size = (N + chunks - 1) // chunks
        evals = np.zeros(chunks)
        for c in prange(chunks):
            a = min(N, c * size)
            b = min(N, a + size)
            if b > a:
                part = np.empty((t_eval.size, n, b - a))
                result = lockstep(y0[:, a:b].copy(), t_eval.copy(), rtol,
                                  atol, ctx, part)
                evals[c] = result[2] * (b - a)
                out[:, :, a:b] = part
        return 0, 0, evals.sum() / N
    return run


def package_stage(rhs):
    """(a): the stage of `make_lockstep` calling the package's `rhs` per run.

    ``ctx = (theta (N, ntheta), table (N, nin, nt), times, z, dz, uin,
    sig)``: the runs' parameter vectors and input tables (as the batch
    holds them) and one run's scratch vectors.
    """
    @njit(fastmath=False, error_model="numpy")
    def stage(t, Y, F, ctx):
        theta, table, times, z, dz, uin, sig = ctx
        n, N = Y.shape
        for r in range(N):
            for i in range(n):
                z[i] = Y[i, r]
            inputs_at(t, times, table[r], uin)
            rhs(t, z, uin, theta[r], dz, sig)
            for i in range(n):
                F[i, r] = dz[i]
    return stage


def rows_stage():
    """(b): the stage of `make_lockstep` on whole rows, ``ctx = (p,)``.

    `peers_loop.make_fill` compiled by numba with ``np.cos``/``np.sin``:
    every state entry is a row of N runs, each expression a loop over
    them.
    """
    fill = njit(fastmath=False, error_model="numpy")(
        make_fill(np.cos, np.sin))

    @njit(fastmath=False, error_model="numpy")
    def stage(t, Y, F, ctx):
        fill(Y, ctx[0], F)
    return stage


def column_stage():
    """(b'): `peers_loop.make_fill` run by run inside the loop over runs.

    The same function on one run's column ``Y[:, r]`` (a strided view),
    with ``math.cos``/``math.sin``: scalar code, no temporaries, the
    contrast to `rows_stage`'s array expressions. ``ctx = (p,)``.
    """
    fill = njit(fastmath=False, error_model="numpy")(
        make_fill(math.cos, math.sin))

    @njit(fastmath=False, error_model="numpy")
    def stage(t, Y, F, ctx):
        p = ctx[0]
        for r in range(Y.shape[1]):
            fill(Y[:, r], p, F[:, r])
    return stage


_PER_RUN_MODULE = """\
import math
import numpy as np
from numba import njit, prange
from scipy.integrate import RK45 as _RK45
from peers_loop import make_fill
from mrac_control.engine.dopri import _C as _RK45_C
NSIG = NOUT = 1
_fill = njit(cache=True, error_model="numpy")(make_fill(math.cos, math.sin))


@njit(cache=True, nogil=True, error_model="numpy")
def rhs(t, z, uin, theta, dz, sig):
    _fill(z, theta, dz)


@njit(cache=True, nogil=True, error_model="numpy")
def out_fn(t, z, uin, theta, y, sig):
    pass


"""


def per_run_integrator():
    """(b') per run: the package's own integrator on `make_fill`.

    The template of `mrac_control.engine.dopri` (the integrator the
    batch compiles into every loop module) with ``rhs`` = `make_fill`
    (its parameters as theta), written to a module in the temporary
    folder and imported, so numba caches it. Returns its
    ``integrate_serial``.
    """
    from mrac_control.engine.dopri import SOURCE

    folder = pathlib.Path(tempfile.gettempdir()) / "mrac_control_lockstep"
    folder.mkdir(parents=True, exist_ok=True)
    text = _PER_RUN_MODULE + SOURCE
    name = "lockstep_per_run_" + hashlib.sha1(text.encode()).hexdigest()[:12]
    path = folder / f"{name}.py"
    if not path.exists():
        path.write_text(text)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module.integrate_serial


def numpy_lockstep(y0, t_eval, rtol, atol, p, out):
    """(b) with numpy: the lockstep integrator in whole-array operations.

    The same algorithm as `make_lockstep` on `peers_loop.make_fill` with
    numpy rows; returns (steps, rejected steps, evaluations per run).
    """
    fill = make_fill(np.cos, np.sin)
    n, N = y0.shape

    def stage(t, y, f):
        fill(y, p, f)

    K = np.empty((7, n, N))
    y = y0.copy()
    t0, tf = t_eval[0], t_eval[-1]
    stage(t0, y, K[0])
    sc = atol + np.abs(y) * rtol
    d0 = np.sqrt(np.mean((y / sc) ** 2, axis=0))
    d1 = np.sqrt(np.mean((K[0] / sc) ** 2, axis=0))
    h0 = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / d1)
    h0 = min(h0.min(), tf - t0)
    stage(t0 + h0, y + h0 * K[0], K[1])
    d2 = np.sqrt(np.mean(((K[1] - K[0]) / sc) ** 2, axis=0)) / h0
    h1 = np.where((d1 <= 1e-15) & (d2 <= 1e-15), max(1e-6, h0 * 1e-3),
                  (0.01 / np.maximum(d1, d2)) ** (-_EXPONENT))
    h_abs = min(100 * h0, tf - t0, h1.min())
    nfev, steps, rejects, k, t = 2, 0, 0, 0, t0
    while k < t_eval.size and t_eval[k] <= t0:
        out[k] = y
        k += 1
    while t < tf:
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        h_abs = max(h_abs, min_step)
        rejected = False
        while True:
            if not h_abs >= min_step:
                return steps, rejects, -nfev
            t_new = min(t + h_abs, tf)
            h = t_new - t
            h_abs = abs(h)
            for s in range(1, 6):
                stage(t + _C[s] * h,
                      y + h * np.tensordot(_A[s, :s], K[:s], 1), K[s])
            y_new = y + h * np.tensordot(_B, K[:6], 1)
            stage(t_new, y_new, K[6])
            nfev += 6
            sc = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            err = h * np.tensordot(_E, K, 1) / sc
            norm = float(np.sqrt(np.mean(err * err, axis=0)).max())
            if norm < 1:
                factor = (_MAX_FACTOR if norm == 0 else
                          min(_MAX_FACTOR, _SAFETY * norm ** _EXPONENT))
                h_abs *= min(1.0, factor) if rejected else factor
                break
            h_abs *= max(_MIN_FACTOR, _SAFETY * norm ** _EXPONENT)
            rejected = True
            rejects += 1
        if k < t_eval.size and t_eval[k] <= t_new:
            Q = np.tensordot(K, _P, axes=(0, 0))      # (n, N, 4)
            while k < t_eval.size and t_eval[k] <= t_new:
                x = (t_eval[k] - t) / h
                out[k] = y + h * (Q @ (x ** np.arange(1, 5)))
                k += 1
        t = t_new
        y = y_new
        K[0] = K[6]
        steps += 1
    return steps, rejects, nfev


# --- the measurement ------------------------------------------------------

def _package_runs(scenario, postures):
    return [scenario.replace(posture_a=tuple(p)) for p in postures]


def _batch(runs, grid, tol, specialise=False):
    """The package's per-run batch; final states (N, nz), nfev, labels."""
    batch = twr.batch.simulate_batch(runs, timepts=grid, rtol=tol[0],
                                     atol=tol[1], specialise=specialise)
    return batch.states[:, :, -1], batch.nfev, batch.state_labels


#: The path every row is compared with.
PACKAGE = "package batch, per-run steps"

#: The compiled integrators, kept across N (numba compiles each once).
_COMPILED = {}


def _compiled(key, build):
    if key not in _COMPILED:
        _COMPILED[key] = build()
    return _COMPILED[key]


def _paths(scenario, postures, grid):
    """name -> (rtol, prepare() -> call() -> (final (N, nz), evals/run)).

    Final states in the package's state order. Each prepare builds what
    its path needs (and compiles it) outside the timed call; atol is
    rtol / 100 throughout, as the package's defaults.
    """
    runs = _package_runs(scenario, postures)
    n_runs = len(runs)

    def package(specialise):
        def prepare():
            _batch(runs[:2], grid[:2], (RTOL, ATOL), specialise)   # cache

            def call():
                final, nfev, _ = _batch(runs, grid, (RTOL, ATOL), specialise)
                return final, float(nfev.mean())
            return call
        return prepare

    group, = group_runs(runs, ["mrac"] * n_runs, grid, None)
    code = group.code
    order = [code.state_labels.index(label) for label in LABELS]

    def stepping(parallel):
        # the package's per-run stepping alone: its compiled integrator
        # on the built group, without building the runs or the outputs
        def prepare():
            def call():
                outcome = integrate_group(
                    group, grid, rtol=RTOL, atol=ATOL, max_step=np.inf,
                    gain_bound="auto", max_steps=DEFAULT_MAX_STEPS,
                    engine="compiled_dopri", parallel=parallel,
                    specialise=True)
                return outcome.states[:, :, -1], float(outcome.nfev.mean())
            return call
        return prepare

    def lockstep_a(specialise, rtol):
        def prepare():
            module = code.module(True, group.theta if specialise else None)
            integrate = _compiled(("a", module.__name__),
                                  lambda: make_lockstep(
                                      package_stage(module.rhs)))
            y0 = np.ascontiguousarray(group.z0.T)
            nz = y0.shape[0]
            ctx = (group.theta, group.table, grid, np.empty(nz),
                   np.empty(nz), np.empty(group.table.shape[1]),
                   np.zeros(module.NSIG))
            out = np.empty((grid.size, nz, n_runs))

            def call():
                nfev = integrate(y0, grid, rtol, rtol / 100, ctx, out)[2]
                return out[-1].T.copy(), float(nfev)
            return call
        return prepare

    p = loop_parameters(scenario)
    y0_rows = np.ascontiguousarray(initial_states(scenario, postures).T)

    def rows(build, rtol):
        # a lockstep on peers_loop's rhs, in peers_loop's state order
        def prepare():
            integrate = build()
            out = np.empty((grid.size, len(LABELS), n_runs))

            def call():
                nfev = integrate(y0_rows, grid, rtol, rtol / 100, (p,),
                                 out)[2]
                final = np.empty((n_runs, len(LABELS)))
                final[:, order] = out[-1].T
                return final, float(nfev)
            return call
        return prepare

    def over_runs():
        return _compiled("b", lambda: make_lockstep(rows_stage()))

    def threads():
        return _compiled("b2", lambda: make_parallel(over_runs()))

    def columns():
        return _compiled("b'", lambda: make_lockstep(column_stage()))

    def one_by_one(build):
        # the same integrator on one run at a time: per-run stepping
        def make():
            integrate = build()

            def each(y0, t_eval, rtol, atol, ctx, out):
                part = np.empty((t_eval.size, y0.shape[0], 1))
                evals = 0.0
                for r in range(y0.shape[1]):
                    evals += integrate(y0[:, r:r + 1].copy(), t_eval, rtol,
                                       atol, ctx, part)[2]
                    out[:, :, r] = part[:, :, 0]
                return 0, 0, evals / y0.shape[1]
            return each
        return make

    def package_integrator():
        integrate = _compiled("per run", per_run_integrator)

        def each(y0, t_eval, rtol, atol, ctx, out):
            n, m = y0.shape
            states = np.empty((m, n, t_eval.size))
            nfev = np.zeros(m, dtype=np.int64)
            integrate(np.ascontiguousarray(y0.T), np.tile(ctx[0], (m, 1)),
                      np.zeros((m, 1, t_eval.size)), t_eval, rtol, atol,
                      np.inf, np.zeros(0, dtype=np.int64), np.zeros((m, 0)),
                      DEFAULT_MAX_STEPS, states, np.zeros(m, dtype=np.int64),
                      np.zeros(m), np.zeros(m, dtype=np.int64), nfev)
            out[:] = np.moveaxis(states, 2, 0).transpose(0, 2, 1)
            return 0, 0, nfev.mean()
        return each

    def numpy_version():
        return lambda y0, t_eval, rtol, atol, ctx, out: numpy_lockstep(
            y0, t_eval, rtol, atol, ctx[0], out)

    equal = EQUAL_ACCURACY_RTOL
    return {
        PACKAGE: (RTOL, package(False)),
        "package batch, per-run steps, specialised": (RTOL, package(True)),
        "package stepping only, specialised, 1 thread":
            (RTOL, stepping(False)),
        "package stepping only, specialised, 2 threads":
            (RTOL, stepping(True)),
        "(a) lockstep, package rhs per run": (RTOL, lockstep_a(False, RTOL)),
        "(a) lockstep, package rhs per run, specialised":
            (RTOL, lockstep_a(True, RTOL)),
        "(a) lockstep, package rhs per run, specialised, equal accuracy":
            (equal, lockstep_a(True, equal)),
        "(b) lockstep, rhs over runs (numba)": (RTOL, rows(over_runs, RTOL)),
        "(b) lockstep, rhs over runs (numba), 2 threads":
            (RTOL, rows(threads, RTOL)),
        "(b') lockstep, rhs run by run in the loop (numba)":
            (RTOL, rows(columns, RTOL)),
        "(b') lockstep, rhs run by run in the loop, equal accuracy":
            (equal, rows(columns, equal)),
        "(b') per-run steps, the same integrator one run at a time":
            (RTOL, rows(one_by_one(columns), RTOL)),
        "(b') per-run steps, the package's integrator on the same rhs":
            (RTOL, rows(package_integrator, RTOL)),
        "(b) lockstep, rhs over runs (numpy)":
            (RTOL, rows(numpy_version, RTOL)),
    }


def _compile_first(integrate_factory):
    """Time prepare() and a first call (numba compiles on the first)."""
    start = time.perf_counter()
    call = integrate_factory()
    result = call()
    return call, result, time.perf_counter() - start


def measure(n_values=(100, 1000, 10000), horizon=20.0, seed=0, repeat=None,
            skip=(), done=None):
    """Time every path at each N; return (rows, info).

    Each row: path, N, output points, first_call_s (prepare, numba's
    compile, one call), seconds and cpu_seconds (best of the repeats),
    runs_per_second, runs_per_cpu_second, cpu_ratio (the row's runs per
    CPU second over the package's per-run batch at the same N),
    rhs_evals_per_run, max_final_diff (largest absolute difference of
    the final states from the reference, over runs and states) and
    max_final_diff_batch (from the package's batch at rtol 1e-9).
    ``done(rows, info)``, when given, is called after each N.
    """
    scenario = twr.paper_scenario()
    postures = perturbed_postures(scenario, max(n_values), seed)
    n_ref = min(max(n_values), 1000)
    T = horizon
    full = np.linspace(0.0, T, int(round(T / scenario.output_spacing)) + 1)
    coarse = np.linspace(0.0, T, max(2, int(round(T)) + 1))
    info = {"horizon": T, "rtol": RTOL, "atol": ATOL, "tight": TIGHT,
            "seed": seed, "reference_runs": n_ref}
    reference = {}
    for grid in {full.size: full, coarse.size: coarse}.values():
        reference[grid.size] = _batch(
            _package_runs(scenario, postures[:n_ref]), grid, TIGHT)[0]
    rows = []
    for n in n_values:
        grid = full if n <= 1000 else coarse
        ref = reference[grid.size]
        m = min(n, n_ref)
        reps = repeat or {100: 3, 1000: 2}.get(n, 1)   # N > 1000: one call
        prepared = {}
        tols = {}
        if n > 1000:                # compile at N = 2, then one call
            for name, (rtol, prepare) in _paths(scenario, postures[:2],
                                                grid).items():
                if name not in skip and "numpy" not in name:
                    _compile_first(prepare)
        for name, (rtol, prepare) in _paths(scenario, postures[:n],
                                            grid).items():
            if name in skip or (n > 100 and "numpy" in name):
                continue
            if n > 1000:
                start = time.perf_counter()
                call = prepare()
                prepared[name] = (call, None, time.perf_counter() - start)
            else:
                prepared[name] = _compile_first(prepare)
            tols[name] = rtol
        # the calls in turns, so that a change of load hits every path
        results = {}

        def keeping(name, call):
            def kept():
                results[name] = call()
            return kept
        times = interleaved([keeping(name, call) for name, (call, _, _)
                             in prepared.items()], reps)
        batch_final = None
        for (name, (_, _, first)), (wall, cpu) in zip(prepared.items(),
                                                      times):
            final, evals = results[name]
            if batch_final is None:
                batch_final = final
            rows.append({
                "path": name, "N": n, "rtol": tols[name],
                "output_points": int(grid.size),
                "first_call_s": first, "seconds": min(wall),
                "cpu_seconds": min(cpu), "repeats": reps,
                "runs_per_second": n / min(wall),
                "runs_per_cpu_second": n / min(cpu),
                "rhs_evals_per_run": evals,
                "max_final_diff": float(np.abs(final[:m] - ref[:m]).max()),
                "max_final_diff_batch": float(
                    np.abs(final - batch_final).max()),
                "load_average": os.getloadavg()[0]})
            print(f"  N={n:>5} {name}: {n / min(cpu):.0f} runs/CPU-s, "
                  f"{n / min(wall):.0f} runs/s, load "
                  f"{os.getloadavg()[0]:.1f}", flush=True)
        for row in rows:
            base = next(r for r in rows if r["N"] == row["N"])
            row["cpu_ratio"] = row["runs_per_cpu_second"] / base[
                "runs_per_cpu_second"]
            row["wall_ratio"] = row["runs_per_second"] / base[
                "runs_per_second"]
        if done is not None:
            done(rows, info)
    return rows, info


def markdown(rows, info, start):
    """Return the rows as a markdown table with the machine line."""
    lines = [
        f"Machine: {start['nproc']} CPUs ({start['cpu_model']}), Python "
        f"{start['python']}, numpy {start['numpy']}, numba {start['numba']}; "
        f"load average {start['load_average_start'][0]:.1f} at start, "
        f"{os.getloadavg()[0]:.1f} at end; {start['date']}.",
        "",
        f"One run = the paper scenario over T = {info['horizon']:g} s, robot A's "
        f"start perturbed (seed {info['seed']}); rtol {info['rtol']:g}, atol "
        f"{info['atol']:g}. Reference: the package's per-run batch at rtol "
        f"{info['tight'][0]:g}, atol {info['tight'][1]:g} (the first "
        f"{info['reference_runs']} runs).",
        "",
        "| path | N | rtol | output points | first call s | s (best) | CPU s | "
        "runs/s | runs per CPU s | x package (CPU) | x package (wall) | "
        "rhs evals per run | max final diff from reference | "
        "from package batch | load |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:"
        "|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['path']} | {r['N']} | {r['rtol']:.2g} | "
            f"{r['output_points']} | "
            f"{r['first_call_s']:.1f} | {r['seconds']:.3f} | "
            f"{r['cpu_seconds']:.3f} | {r['runs_per_second']:.0f} | "
            f"{r['runs_per_cpu_second']:.0f} | {r['cpu_ratio']:.2f} | "
            f"{r['wall_ratio']:.2f} | {r['rhs_evals_per_run']:,.0f} | "
            f"{r['max_final_diff']:.1e} | {r['max_final_diff_batch']:.1e} | "
            f"{r['load_average']:.1f} |")
    return "\n".join(lines)


def main(argv=None):
    """Measure; print the table; write results/lockstep.{json,md}."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+",
                        default=[100, 1000, 10000])
    parser.add_argument("--paths", nargs="+", default=None,
                        help="only the paths whose names hold one of these")
    parser.add_argument("--tag", default="lockstep",
                        help="results/<tag>.json and .md (default lockstep)")
    parser.add_argument("--smoke", action="store_true",
                        help="N = 2, T = 0.5 s, one call each, nothing "
                             "written")
    args = parser.parse_args(argv)
    start = machine()
    out = HERE / "results"

    def save(rows, info):       # after each N: a long run keeps its rows
        out.mkdir(exist_ok=True)
        machine_info = dict(start, load_average_end=os.getloadavg())
        (out / f"{args.tag}.json").write_text(json.dumps(
            {"info": info, "machine": machine_info, "rows": rows},
            indent=2))
        (out / f"{args.tag}.md").write_text(markdown(rows, info, start)
                                            + "\n")

    if args.smoke:
        rows, info = measure((2,), horizon=0.5, repeat=1)
    else:
        skip = ()
        if args.paths:
            names = _paths(twr.paper_scenario(), np.zeros((2, 3)) + (
                0.0, 3.0, 0.0), np.linspace(0.0, 1.0, 3))
            skip = [name for name in names if name != PACKAGE and not any(
                part in name for part in args.paths)]
        rows, info = measure(tuple(args.n), skip=skip, done=save)
    print(markdown(rows, info, start))
    return 0


if __name__ == "__main__":
    sys.exit(main())
