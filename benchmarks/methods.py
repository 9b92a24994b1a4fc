#!/usr/bin/env python
"""RK45 against DOP853 on the compiled batch: CPU per paper run.

The paper batch (`twr.batch.simulate_batch`, ``engine='compiled_dopri'``)
over T = 20 s, robot A's start perturbed by a seeded draw (the runs of
`peers.py`), at rtol 1e-9 and atol 1e-11 (the batch's defaults), with
2,001 output points (every 0.01 s, the scenario's spacing) and with 21
(every second), N = 100 and 1000 runs, on the general module and on the
one specialised on the runs' structure. For each setting the two methods
run in turns in this process (`run.interleaved`), so that a change of
the machine's load hits both; CPU is `time.process_time` (all threads).

Per row: CPU ms per run of the whole call (best and median of the
rounds), the same of the stepping alone (`run_groups` on the runs
already built: the integrator, its watches and the first outputs, not
the building of the runs), RK45's CPU over DOP853's, the evaluations per
run, and the largest final-state error of each method against a tight
reference (DOP853 at rtol 1e-13, atol 1e-15) over the N runs.

Usage::

    python benchmarks/methods.py            # about 10 min of CPU with the compiles
    python benchmarks/methods.py --smoke    # N = 4, T = 2 s, one round
    python benchmarks/methods.py --tol 1e-6 1e-9   # other tolerances

Writes ``results/methods.json`` and ``results/methods.md`` (not in --smoke
nor with --tol).
"""

import argparse
import json
import os
import pathlib
import statistics
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from peers_loop import perturbed_postures  # noqa: E402
from run import interleaved, machine  # noqa: E402

from mrac_control import twr  # noqa: E402
from mrac_control.sim.engines import BATCH_ATOL, BATCH_RTOL  # noqa: E402
from mrac_control.twr.batch._runs import group_runs  # noqa: E402
from mrac_control.twr.batch.simulate import run_groups  # noqa: E402

__all__ = ["measure", "markdown", "main", "METHODS", "POINTS"]

METHODS = ("RK45", "DOP853")
#: Output points over the 20 s: the scenario's spacing, and one a second.
POINTS = (2001, 21)
N_VALUES = (100, 1000)
PATHS = {"general": False, "specialised": True}
#: The reference's tolerances.
TIGHT = (1e-13, 1e-15)
#: The issue's moonshot: paper runs per CPU second, DOP853, 21 points.
MOONSHOT = 5000


def _runs(n, seed=0):
    scenario = twr.paper_scenario()
    return [scenario.replace(posture_a=tuple(p))
            for p in perturbed_postures(scenario, n, seed)]


def _whole(runs, grid, method, specialise, tol=(BATCH_RTOL, BATCH_ATOL)):
    """The whole call; returns the batch."""
    return twr.batch.simulate_batch(runs, timepts=grid, rtol=tol[0],
                                    atol=tol[1], method=method,
                                    specialise=specialise)


def _stepping(runs, grid, method, specialise, tol):
    """A call of `run_groups` on the runs built once, outside the timing."""
    groups = group_runs(runs, ["mrac"] * len(runs), grid, None)

    def call():
        return run_groups(groups, grid, rtol=tol[0], atol=tol[1],
                          max_step=np.inf, method=method,
                          specialise=specialise)
    return call


def _cpu_ms(times, n):
    cpu = times[1]
    return 1e3 * min(cpu) / n, 1e3 * statistics.median(cpu) / n


def measure(n_values=N_VALUES, points=POINTS, paths=PATHS, horizon=20.0,
            rounds=3, tol=(BATCH_RTOL, BATCH_ATOL)):
    """Time both methods on every setting; return the rows (dicts)."""
    rows = []
    for n in n_values:
        runs = _runs(n)
        final = np.linspace(0.0, horizon, 2)
        reference = _whole(runs, final, "DOP853", True, TIGHT).states[:, :, -1]
        for count in points:
            grid = np.linspace(0.0, horizon, count)
            for path, special in paths.items():
                for method in METHODS:     # compile (cached on disk), warm
                    _whole(runs[:8], grid, method, special, tol)
                whole = [lambda m=m: _whole(runs, grid, m, special, tol)
                         for m in METHODS]
                stepping = [_stepping(runs, grid, m, special, tol)
                            for m in METHODS]
                times = interleaved(whole + stepping, rounds)
                for k, method in enumerate(METHODS):
                    batch = whole[k]()
                    error = np.abs(batch.states[:, :, -1] - reference)
                    best, median = _cpu_ms(times[k], n)
                    step_best, step_median = _cpu_ms(times[2 + k], n)
                    rows.append({
                        "N": n, "points": count, "path": path,
                        "rtol": tol[0], "atol": tol[1],
                        "method": method, "cpu_ms_per_run": best,
                        "cpu_ms_per_run_median": median,
                        "stepping_cpu_ms_per_run": step_best,
                        "stepping_cpu_ms_per_run_median": step_median,
                        "runs_per_cpu_second": 1e3 / best,
                        "nfev_per_run": float(batch.nfev.mean()),
                        "max_final_error": float(np.nanmax(error)),
                        "rounds": rounds})
                    del batch
    for row in rows:
        rk45 = next(r for r in rows if r["method"] == "RK45" and all(
            r[key] == row[key] for key in ("N", "points", "path")))
        row["rk45_over"] = rk45["cpu_ms_per_run"] / row["cpu_ms_per_run"]
        row["stepping_rk45_over"] = (rk45["stepping_cpu_ms_per_run"]
                                     / row["stepping_cpu_ms_per_run"])
    return rows


def markdown(rows, info):
    """The rows as a markdown table, the machine line and the moonshot."""
    m = info["machine"]
    lines = [
        f"Machine: {m['nproc']} CPUs ({m['cpu_model']}), numpy "
        f"{m['numpy']}, scipy {m['scipy']}, numba {m['numba']}; load "
        f"average {m['load_average_start'][0]:.1f} at start, "
        f"{info['load_average_end'][0]:.1f} at end; {m['date']}. "
        f"rtol {rows[0].get('rtol', BATCH_RTOL):g}, atol "
        f"{rows[0].get('atol', BATCH_ATOL):g}, T = "
        f"{info['horizon']:g} s; CPU ms per run, best of "
        f"{rows[0]['rounds']} (median in brackets).",
        "",
        "| N | points | module | method | whole call | stepping | "
        "RK45 / this (call) | RK45 / this (stepping) | runs per CPU s | "
        "evals per run | final error |",
        "|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['N']} | {r['points']:,} | {r['path']} | {r['method']} | "
            f"{r['cpu_ms_per_run']:.3f} ({r['cpu_ms_per_run_median']:.3f}) | "
            f"{r['stepping_cpu_ms_per_run']:.3f} "
            f"({r['stepping_cpu_ms_per_run_median']:.3f}) | "
            f"{r['rk45_over']:.2f} | {r['stepping_rk45_over']:.2f} | "
            f"{r['runs_per_cpu_second']:,.0f} | {r['nfev_per_run']:,.0f} | "
            f"{r['max_final_error']:.1e} |")
    best = max((r for r in rows if r["method"] == "DOP853"
                and r["points"] == min(r["points"] for r in rows)),
               key=lambda r: r["runs_per_cpu_second"])
    stepping = 1e3 / best["stepping_cpu_ms_per_run"]
    lines += ["", f"Moonshot ({MOONSHOT:,} paper runs per CPU second, "
                  f"DOP853, {best['points']} points): best "
                  f"{best['runs_per_cpu_second']:,.0f} runs per CPU s "
                  f"(N = {best['N']}, {best['path']}), "
                  f"{MOONSHOT / best['runs_per_cpu_second']:.1f}x short; "
                  f"the stepping alone {stepping:,.0f}, "
                  f"{MOONSHOT / stepping:.1f}x short."]
    return "\n".join(lines)


def main(argv=None):
    """Measure; print the table; write results/methods.{json,md}."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true",
                        help="N = 4, T = 2 s, one round, nothing written")
    parser.add_argument("--tol", type=float, nargs=2, default=None,
                        metavar=("RTOL", "ATOL"), help="tolerances (default "
                        f"{BATCH_RTOL:g} {BATCH_ATOL:g}); nothing written")
    args = parser.parse_args(argv)
    tol = tuple(args.tol) if args.tol else (BATCH_RTOL, BATCH_ATOL)
    info = {"machine": machine()}
    start = time.process_time()
    if args.smoke:
        info["horizon"] = 2.0
        rows = measure((4,), (201, 3), {"general": False}, horizon=2.0,
                       rounds=1, tol=tol)
    else:
        info["horizon"] = 20.0
        rows = measure(tol=tol)
    info["load_average_end"] = os.getloadavg()
    info["cpu_seconds_total"] = time.process_time() - start
    table = markdown(rows, info)
    print(table)
    if not args.smoke and args.tol is None:
        out = HERE / "results"
        out.mkdir(exist_ok=True)
        (out / "methods.json").write_text(json.dumps(
            {"info": info, "rows": rows}, indent=2))
        (out / "methods.md").write_text(table + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
