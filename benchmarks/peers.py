#!/usr/bin/env python
"""The paper batch beside its peers: JAX/diffrax, scipy, numbalsoda.

What a user would pick instead of the package for many runs of one ODE,
on the same runs, in one process:

- **package** -- the package's batch path (`package_batch`, the only
  call into the package's simulation code), numba, one adaptive
  Dormand-Prince 5(4) step per run, numba threads over the runs; with
  the general compiled module and with the one specialised on the
  runs' structure (``specialise=True``);
- **jax/diffrax** -- ``jax.jit(jax.vmap(diffeqsolve))`` over the runs,
  ``Dopri5`` with ``PIDController`` (its defaults: an integral
  controller) at the same rtol/atol, float64, CPU;
- **scipy stacked** -- one ``solve_ivp`` over all N runs stacked into
  one state, with one numpy right-hand side for all of them (RK45 and
  DOP853): one step size and one error norm for the whole stack;
- **numbalsoda** -- numbalsoda's ``dop853`` (its closest method: it has
  no Dormand-Prince 5(4)) run by run inside one numba function, when
  numbalsoda is importable.

The peers' right-hand side is written from the paper's equations in
`peers_loop` (not imported from the package). Each run is the paper
scenario over T = 20 s, outputs every 0.01 s, robot A's initial posture
perturbed by a seeded draw (run 0 is the paper's own). For each solver
and N = 1, 100, 1000: the compile or trace time, the best of a few
calls (wall and CPU seconds, runs/s), the package's runs/s over the
peer's, and the largest difference from the package's result: over all
states on the output grid, and of the final posture error.

Usage::

    python benchmarks/peers.py            # a few minutes
    python benchmarks/peers.py --smoke    # N = 2, T = 2 s, one call each

Writes ``results/peers.json`` and ``results/peers.md`` (not in --smoke).
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import solve_ivp

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from peers_loop import (LABELS, N_STATES, initial_states,  # noqa: E402
                        loop_parameters, make_fill, perturbed_postures,
                        posture_error)
from run import machine, timed  # noqa: E402

from mrac_control import twr  # noqa: E402
from mrac_control.sim.engines import BATCH_ATOL, BATCH_RTOL  # noqa: E402

__all__ = ["package_batch", "measure", "describe", "markdown", "main",
           "SOLVERS"]

RTOL, ATOL = BATCH_RTOL, BATCH_ATOL
#: Step budget of every solver (the package's default, 10,000).
MAX_STEPS = 10_000


def package_batch(scenario, postures_a, grid, rtol, atol, specialise=False):
    """Run the package's batch; return states (N, nt, N_STATES), nfev (N,).

    The one call into the package's simulation code: repoint it here
    when the batch API moves. The states come back in `peers_loop`'s
    order, picked by label.
    """
    runs = [scenario.replace(posture_a=tuple(p)) for p in postures_a]
    batch = twr.batch.simulate_batch(runs, timepts=grid, rtol=rtol, atol=atol,
                                     specialise=specialise)
    index = [batch.state_labels.index(label) for label in LABELS]
    return np.moveaxis(batch.states[:, index, :], 1, 2), batch.nfev


def _package(specialise):
    def solver(scenario, grid):
        def prepare(y0):
            # loads the compiled loop from the disk cache (see
            # `cold_compile_seconds` for an empty cache)
            package_batch(scenario, y0[:1, :3], grid[:2], RTOL, ATOL,
                          specialise)

            def call():
                return package_batch(scenario, y0[:, :3], grid, RTOL, ATOL,
                                     specialise)
            return call, lambda out: (out[0], out[1].mean())
        return prepare
    return solver


def _scipy(method):
    def solver(scenario, grid):
        p = loop_parameters(scenario)
        fill = make_fill(np.cos, np.sin)

        def prepare(y0):
            n = len(y0)

            def rhs(t, flat):
                out = np.empty((N_STATES, n))
                fill(flat.reshape(N_STATES, n), p, out)
                return out.ravel()

            def call():
                return solve_ivp(rhs, (grid[0], grid[-1]), y0.T.ravel(),
                                 method=method, t_eval=grid, rtol=RTOL,
                                 atol=ATOL)

            return call, lambda sol: (np.moveaxis(
                sol.y.reshape(N_STATES, n, -1), 0, 2), sol.nfev)
        return prepare
    return solver


def _jax(scenario, grid):
    import jax
    jax.config.update("jax_enable_x64", True)
    jax.config.update("jax_platforms", "cpu")
    import diffrax
    import jax.numpy as jnp

    p = loop_parameters(scenario)
    fill = make_fill(jnp.cos, jnp.sin)

    def rhs(t, z, args):
        out = [None] * N_STATES
        fill(z, p, out)
        return jnp.stack(out)

    def one(z0):
        # ForwardMode: a plain while loop, no checkpoints for a backward
        # pass (the default adjoint's), which nothing here takes
        solution = diffrax.diffeqsolve(
            diffrax.ODETerm(rhs), diffrax.Dopri5(), t0=grid[0], t1=grid[-1],
            dt0=None, y0=z0, saveat=diffrax.SaveAt(ts=jnp.asarray(grid)),
            stepsize_controller=diffrax.PIDController(rtol=RTOL, atol=ATOL),
            max_steps=MAX_STEPS, adjoint=diffrax.ForwardMode())
        return solution.ys, solution.stats["num_steps"]

    batched = jax.jit(jax.vmap(one))

    def prepare(y0):
        y0 = jnp.asarray(y0)
        compiled = batched.lower(y0).compile()

        def call():
            return jax.block_until_ready(compiled(y0))
        # under vmap every run takes as many steps as the slowest one
        return call, lambda out: (np.asarray(out[0]),
                                  6 * int(np.max(out[1])) + 1)
    return prepare


def _numbalsoda(scenario, grid):
    import math

    import numba
    from numbalsoda import dop853, lsoda_sig

    # the parameters, and a last slot that counts the evaluations
    p = np.append(loop_parameters(scenario), 0.0)
    fill = numba.njit(make_fill(math.cos, math.sin))

    @numba.cfunc(lsoda_sig)
    def rhs(t, z, dz, data):
        args = numba.carray(data, (p.size,))
        args[p.size - 1] += 1.0
        fill(numba.carray(z, (N_STATES,)), args,
             numba.carray(dz, (N_STATES,)))

    address = rhs.address

    @numba.njit
    def many(y0, grid, p, rtol, atol):
        out = np.empty((y0.shape[0], grid.size, y0.shape[1]))
        evals = np.empty(y0.shape[0])
        for k in range(y0.shape[0]):
            args = p.copy()
            out[k], ok = dop853(address, y0[k], grid, args, rtol, atol,
                                MAX_STEPS)
            evals[k] = args[-1]
            if not ok:
                out[k] = np.nan
        return out, evals

    def prepare(y0):
        many(y0[:1], grid[:2], p, RTOL, ATOL)      # compile
        return ((lambda: many(y0, grid, p, RTOL, ATOL)),
                lambda out: (out[0], out[1].mean()))
    return prepare


def _optional(module, build):
    def solver(scenario, grid):
        try:
            __import__(module)
        except ImportError:
            return None
        return build(scenario, grid)
    return solver


#: name -> solver(scenario, grid) -> prepare(y0) -> (call, to_states),
#: or None when the peer is not installed. prepare compiles.
SOLVERS = {
    "package (numba batch)": _package(False),
    "package (numba batch, specialised)": _package(True),
    "jax/diffrax Dopri5, vmap": _optional("diffrax", _jax),
    "scipy solve_ivp RK45, stacked": _scipy("RK45"),
    "scipy solve_ivp DOP853, stacked": _scipy("DOP853"),
    "numbalsoda dop853, run by run": _optional("numbalsoda", _numbalsoda),
}


def cold_compile_seconds():
    """Seconds of the package's first batch on an empty cache.

    A subprocess with fresh numba and generated-module caches runs a
    2-run batch of the paper scenario; its import is not counted.
    """
    code = ("import time; from mrac_control import twr; "
            "s = twr.paper_scenario(); t = time.perf_counter(); "
            "twr.batch.simulate_batch([s] * 2, horizon=1.0); "
            "print(time.perf_counter() - t)")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache,
                   MRAC_CONTROL_CACHE=os.path.join(cache, "mrac"))
        done = subprocess.run([sys.executable, "-c", code], env=env,
                              capture_output=True, text=True, check=True)
    return float(done.stdout.split()[-1])


def measure(n_values=(1, 100, 1000), horizon=20.0, repeat=None, seed=0,
            cold=True):
    """Time every installed solver; return a list of rows (dicts).

    Each row: solver, N, compile_s (making the solver ready for N runs:
    jax's trace and XLA compile for that shape; numba's compile of
    numbalsoda's right-hand side and driver, at the first N; loading the
    package's compiled loop from its disk cache), after one untimed
    call:
    seconds and cpu_seconds (best of `repeat`), runs_per_second and
    runs_per_cpu_second, package_ratio and package_cpu_ratio (the
    package's rate over this row's), rhs_evals_per_run (the package's
    mean; scipy's stacked count, which every run pays; under jax's vmap
    the slowest run's count, which every run pays; None when the solver
    does not say), max_state_diff and max_posture_diff (largest
    absolute differences from the package's result for the same runs).
    Missing peers are left out.
    """
    scenario = twr.paper_scenario()
    T = horizon
    grid = np.linspace(0.0, T, int(round(T / scenario.output_spacing)) + 1)
    postures = perturbed_postures(scenario, max(n_values), seed)
    solvers = {name: build(scenario, grid) for name, build in SOLVERS.items()}
    rows, reference = [], {}
    for n in n_values:
        y0 = initial_states(scenario, postures[:n])
        reps = repeat or {1: 5, 100: 3}.get(n, 2)
        for name, prepare in solvers.items():
            if prepare is None:
                continue
            start = time.perf_counter()
            call, to_states = prepare(y0)
            compile_s = time.perf_counter() - start
            first = call()
            wall, cpu = timed(call, reps)
            states, evals = to_states(first)
            reference.setdefault(n, states)
            diff = np.abs(states - reference[n])
            posture = np.abs(posture_error(states[:, -1])
                             - posture_error(reference[n][:, -1]))
            rows.append({"solver": name, "N": n, "compile_s": compile_s,
                         "seconds": min(wall), "cpu_seconds": min(cpu),
                         "repeats": reps, "runs_per_second": n / min(wall),
                         "runs_per_cpu_second": n / min(cpu),
                         "rhs_evals_per_run": evals,
                         "max_state_diff": float(np.nanmax(diff)),
                         "max_posture_diff": float(np.nanmax(posture)),
                         "finite": bool(np.isfinite(states).all())})
            del first, states, diff
    for row in rows:
        package = next(r for r in rows if r["N"] == row["N"])
        row["package_ratio"] = (package["runs_per_second"]
                                / row["runs_per_second"])
        row["package_cpu_ratio"] = (package["runs_per_cpu_second"]
                                    / row["runs_per_cpu_second"])
    cold_s = cold_compile_seconds() if cold else None
    return rows, {"horizon": T, "output_points": int(grid.size), "rtol": RTOL,
                  "atol": ATOL, "seed": seed, "package_cold_compile_s": cold_s}


def describe(extra, machine_info):
    """Return the run's description: `measure`'s info, machine, versions."""
    versions = {}
    for module in ("jax", "diffrax", "numbalsoda"):
        try:
            versions[module] = __import__(module).__version__
        except (ImportError, AttributeError):
            versions[module] = None
    machine_info = dict(machine_info, load_average_end=os.getloadavg())
    return {**extra, "machine": machine_info, "versions": versions}


def runs_text(info):
    """The runs of `measure`'s `info` in words (the horizon, outputs, tolerances)."""
    return (f"the paper scenario over T = {info['horizon']:g} s, "
            f"{info['output_points']} output points, robot A's start "
            f"perturbed (seed {info['seed']}), rtol {info['rtol']:g}, atol "
            f"{info['atol']:g}")


def markdown(rows, info):
    """Return the rows as a markdown table with the machine line."""
    m = info["machine"]
    peers = ", ".join(f"{k} {v}" for k, v in info["versions"].items() if v)
    lines = [
        f"Machine: {m['nproc']} CPUs ({m['cpu_model']}), Python "
        f"{m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, numba "
        f"{m['numba']}, {peers}; load average "
        f"{m['load_average_start'][0]:.1f} at start, "
        f"{m['load_average_end'][0]:.1f} at end; {m['date']}.",
        "",
        f"One run = {runs_text(info)}.",
        "",
        "| solver | N | compile s | s (best) | CPU s | runs/s | "
        "runs per CPU s | package x (wall) | package x (CPU) | "
        "rhs evals per run | max state diff | max posture diff at T |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        evals = r["rhs_evals_per_run"]
        lines.append(
            f"| {r['solver']} | {r['N']} | {r['compile_s']:.2f} | "
            f"{r['seconds']:.4f} | {r['cpu_seconds']:.4f} | "
            f"{r['runs_per_second']:.1f} | {r['runs_per_cpu_second']:.1f} | "
            f"{r['package_ratio']:.2f} | {r['package_cpu_ratio']:.2f} | "
            f"{'-' if evals is None else f'{evals:,.0f}'} | "
            f"{r['max_state_diff']:.1e} | {r['max_posture_diff']:.1e} |")
    if info.get("package_cold_compile_s") is not None:
        lines += ["", f"The package's first batch on an empty cache "
                      f"(compile of its loop and integrator): "
                      f"{info['package_cold_compile_s']:.1f} s."]
    return "\n".join(lines)


def main(argv=None):
    """Measure; print the table; write results/peers.{json,md}."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true",
                        help="N = 2, T = 2 s, one call each, nothing written")
    args = parser.parse_args(argv)
    start = machine()
    if args.smoke:
        rows, extra = measure((2,), horizon=2.0, repeat=1, cold=False)
    else:
        rows, extra = measure()
    info = describe(extra, start)
    table = markdown(rows, info)
    print(table)
    if not args.smoke:
        out = HERE / "results"
        out.mkdir(exist_ok=True)
        (out / "peers.json").write_text(json.dumps(
            {"info": info, "rows": rows}, indent=2))
        (out / "peers.md").write_text(table + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
