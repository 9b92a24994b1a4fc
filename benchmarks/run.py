#!/usr/bin/env python
"""Speed of the fast paths against the interconnected loop.

Measures, in one process and one run:

(a) the interconnected loop (`twr.simulate`, control.interconnect +
    control.input_output_response), the paper scenario over T = 20 s;
(b) the same equations as a hand-written numpy right-hand side
    (`handwritten.py`) with scipy.integrate.solve_ivp, same tolerances:
    the yardstick;
(c) the fused loop (`twr.batch.simulate_fused`): the direct solve_ivp driver
    and python-control's `input_output_response` driver;
(d) the paper batch (`twr.batch.simulate_batch`), N = 1, 100, 1000, numba
    engine at the batch tolerances (rtol = 1e-9) and at (a)'s; the
    Python engine for N = 10;
(e) a realistic-robot batch: figure eight, wheel limit (scale), lag
    0.2 s, slip 0.9, noise 2 cm at 10 Hz, a different seed per run,
    N = 1000;
(f) the same realistic Monte Carlo through `twr.sweeps.monte_carlo` against a
    loop of `twr.simulate` over 5 of its runs (each takes about a minute
    at the batch tolerance, rtol = 1e-9);
(g) the cold compile of each loop structure of (d) and (e): a fresh
    process with empty caches (``MRAC_CONTROL_CACHE``, ``NUMBA_CACHE_DIR``)
    runs a batch of 2 runs over 1 s; the compile time is what the engine
    reports on stderr, the first call's time beside it, then a second
    call's (the run itself).

Each timing is the best of a few repeats (the machine is shared; the
median is kept in the JSON too). Writes ``results/latest.json`` and
``results/latest.md`` next to this file.

Usage::

    python benchmarks/run.py [--quick] [--no-cold-compile]
"""

import argparse
import cProfile
import datetime
import json
import os
import pathlib
import platform
import pstats
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import control  # noqa: E402
import scipy  # noqa: E402

from handwritten import solve_paper  # noqa: E402
from mrac_control import twr  # noqa: E402
from mrac_control.kernel.jit import numba_available  # noqa: E402
from mrac_control.twr.batch.simulate import DEFAULT_ATOL, DEFAULT_RTOL  # noqa: E402

T = 20.0
#: Tolerances of twr.simulate (and so of (a), (b), (c)).
TOL_A = (1e-6, 1e-9)
TOL_BATCH = (DEFAULT_RTOL, DEFAULT_ATOL)
__all__ = ["main", "machine", "markdown", "timed", "interleaved",
           "realistic_base", "cold_compile"]

#: The issue's targets.
TARGETS = {"paper_batch_runs_per_second": 3000,
           "realistic_batch_runs_per_second": 500,
           "monte_carlo_speedup_over_loop": 200,
           "fused_direct_over_handwritten": 1.2}


def realistic_base():
    """The realistic scenario of (e) and (f): figure eight, all effects."""
    robot = twr.RobotOptions(max_wheel_speed=15.0, saturation="scale",
                             time_constant=0.2, slip=0.9, noise_std=0.02,
                             noise_spacing=0.1)
    return twr.trajectory_scenario(twr.figure_eight(),
                                   offset=(0.5, -0.5, 0.3), robot=robot)


def machine():
    """Return a description of the machine and the software."""
    model = "unknown"
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        import numba
        numba_version = numba.__version__
    except ImportError:
        numba_version = None
    return {
        "date": datetime.datetime.now().isoformat(timespec="seconds"),
        "nproc": len(os.sched_getaffinity(0)), "cpu_model": model,
        "platform": platform.platform(), "python": platform.python_version(),
        "numpy": np.__version__, "scipy": scipy.__version__,
        "control": control.__version__, "numba": numba_version,
        "load_average_start": os.getloadavg(),
    }


def timed(func, repeat):
    """Return (wall, cpu) durations of `repeat` calls of func().

    CPU time is the process's (all threads), so it does not grow when
    other programs share the cores.
    """
    wall, cpu = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        func()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return wall, cpu


def interleaved(funcs, rounds):
    """Time several functions in turns, so that load changes hit all.

    Returns a list of (wall, cpu) per function, as `timed`.
    """
    results = [([], []) for _ in funcs]
    for _ in range(rounds):
        for func, (wall, cpu) in zip(funcs, results):
            w, c = timed(func, 1)
            wall += w
            cpu += c
    return results


#: (g): loop structure -> the batch of 2 runs that compiles it.
COLD_STRUCTURES = {
    "paper (d)": "runs = [twr.paper_scenario()] * 2",
    "realistic (e)": "from run import realistic_base\n"
                     "real = realistic_base()\n"
                     "runs = [real.replace(robot=real.robot.replace("
                     "noise_seed=s)) for s in range(2)]",
}

_COLD = """
import sys, time
sys.path.insert(0, {here!r})
start = time.perf_counter()
from mrac_control import twr
imported = time.perf_counter() - start
{runs}
start = time.perf_counter()
twr.batch.simulate_batch(runs, horizon=1.0)
first = time.perf_counter() - start
start = time.perf_counter()
twr.batch.simulate_batch(runs, horizon=1.0)
print(imported, first, time.perf_counter() - start)
"""

_COMPILED = re.compile(r"compiled the loop '(.*)' \((\w+)\) in ([\d.]+) s")


def cold_compile(structures=None):
    """Return the cold compile of each loop structure, from empty caches.

    Each structure runs in a fresh process whose ``MRAC_CONTROL_CACHE``
    and ``NUMBA_CACHE_DIR`` are empty folders: what a first run on a
    new machine pays.

    Returns
    -------
    list of dict
        Per structure: the compile seconds per compiled function (as
        the engine reports them on stderr) and their sum, the import,
        the first batch call (compile and run) and a second call.
    """
    rows = []
    for name, runs in (structures or COLD_STRUCTURES).items():
        with tempfile.TemporaryDirectory() as tmp:
            env = {**os.environ, "MRAC_CONTROL_CACHE": f"{tmp}/mc",
                   "NUMBA_CACHE_DIR": f"{tmp}/numba"}
            done = subprocess.run(
                [sys.executable, "-c", _COLD.format(here=str(HERE),
                                                    runs=runs)],
                capture_output=True, text=True, env=env, check=True)
        imported, first, second = map(float, done.stdout.split()[-3:])
        compiles = {entry: float(seconds) for _, entry, seconds
                    in _COMPILED.findall(done.stderr)}
        rows.append({"structure": name, "compile_seconds": compiles,
                     "compile_total": sum(compiles.values()),
                     "import_seconds": imported,
                     "first_call_seconds": first,
                     "second_call_seconds": second})
    return rows


def profile_fused(scenario):
    """Return the top entries of a profile of one fused simulation."""
    profiler = cProfile.Profile()
    profiler.enable()
    twr.batch.simulate_fused(scenario, horizon=T)
    profiler.disable()
    stats = pstats.Stats(profiler)
    total = stats.total_tt
    rows = []
    for (filename, line, func), (cc, nc, tt, ct, _) in stats.stats.items():
        rows.append({"function": f"{pathlib.Path(filename).name}:{line}"
                                 f"({func})", "calls": nc,
                     "tottime_share": tt / total, "cumtime_share": ct / total})
    rows.sort(key=lambda row: -row["tottime_share"])
    return rows[:8]


def main(argv=None):
    """Run the benchmarks; print the table and write the results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="fewer repeats")
    parser.add_argument("--no-cold-compile", action="store_true",
                        dest="no_cold", help="skip (g), the cold compiles")
    args = parser.parse_args(argv)
    repeat = 1 if args.quick else 3

    scenario = twr.paper_scenario()
    checked = scenario.check()
    _, x0 = twr.build_loop(scenario)
    grid = twr.time_points(scenario, T)
    real = realistic_base()
    real_runs = [real.replace(robot=real.robot.replace(noise_seed=s))
                 for s in range(1000)]
    info = machine()
    # (g) first, before this process loads the cores with its own work
    cold = [] if args.no_cold else cold_compile()

    # Warm-up: imports, numba's cache (compiles a loop once per machine).
    twr.simulate(scenario, horizon=1.0)
    twr.batch.simulate_fused(scenario, horizon=1.0)
    twr.batch.simulate_batch([scenario] * 2, horizon=1.0)
    twr.batch.simulate_batch(real_runs[:2], horizon=1.0)
    twr.sweeps.monte_carlo(4, real, seed=0, horizon=1.0, progress=False)

    rows = []

    def record(label, kind, times, n=1, engine=None, tol=TOL_A):
        wall, cpu = times
        rows.append({"label": label, "kind": kind, "N": n, "engine": engine,
                     "rtol": tol[0], "atol": tol[1], "seconds": min(wall),
                     "seconds_median": statistics.median(wall),
                     "cpu_seconds": min(cpu), "repeats": len(wall)})

    record("(a) interconnected loop", "a",
           timed(lambda: twr.simulate(scenario, horizon=T), repeat))
    funcs = [lambda: solve_paper(checked, x0, grid, *TOL_A),
             lambda: twr.batch.simulate_fused(scenario, horizon=T),
             lambda: twr.batch.simulate_fused(scenario, horizon=T,
                                         driver="input_output_response")]
    times = interleaved(funcs, 4 * repeat)
    record("(b) hand-written rhs + solve_ivp", "b", times[0])
    record("(c) fused loop, direct solve_ivp driver", "c", times[1],
           engine="numba" if numba_available() else "python")
    record("(c) fused loop, input_output_response driver", "c_ioresp",
           times[2], engine="numba" if numba_available() else "python")
    for tol in (TOL_BATCH, TOL_A):
        for n in (1, 100, 1000):
            reps = {1: 3 * repeat, 100: repeat, 1000: max(1, repeat - 1)}[n]
            runs = [scenario] * n
            record("(d) paper batch", "d", timed(
                lambda: twr.batch.simulate_batch(runs, horizon=T, rtol=tol[0],
                                            atol=tol[1]), reps),
                n=n, engine="numba", tol=tol)
    record("(d) paper batch, Python engine", "d_python", timed(
        lambda: twr.batch.simulate_batch([scenario] * 10, horizon=T, engine="python"),
        1), n=10, engine="python", tol=TOL_BATCH)
    record("(e) realistic batch (figure eight, all effects)", "e", timed(
        lambda: twr.batch.simulate_batch(real_runs), max(1, repeat - 1)),
        n=1000, engine="numba", tol=TOL_BATCH)
    record("(f) realistic monte_carlo with metrics", "f", timed(
        lambda: twr.sweeps.monte_carlo(1000, real, seed=0, progress=False),
        max(1, repeat - 1)), n=1000, engine="numba", tol=TOL_BATCH)
    record("(f0) loop of twr.simulate on the realistic runs", "f0", timed(
        lambda: [twr.simulate(run, rtol=TOL_BATCH[0], atol=TOL_BATCH[1])
                 for run in real_runs[:5]], 1), n=5, tol=TOL_BATCH)

    a = next(r for r in rows if r["kind"] == "a")["seconds"]
    b = next(r for r in rows if r["kind"] == "b")["seconds"]
    f0 = next(r for r in rows if r["kind"] == "f0")
    for row in rows:
        row["runs_per_second"] = row["N"] / row["seconds"]
        row["runs_per_cpu_second"] = row["N"] / row["cpu_seconds"]
        row["over_handwritten"] = row["seconds"] / row["N"] / b
        row["speedup_over_loop"] = row["N"] * a / row["seconds"]
    for row in rows:
        if row["kind"] in ("e", "f"):
            row["speedup_over_loop"] = (f0["seconds"] / f0["N"]
                                        / (row["seconds"] / row["N"]))

    profile = profile_fused(scenario)
    solution = solve_paper(checked, x0, grid, *TOL_A)
    info["load_average_end"] = os.getloadavg()
    result = {"machine": info, "horizon": T, "targets": TARGETS, "rows": rows,
              "fused_profile": profile, "cold_compile": cold,
              "rhs_evaluations": int(solution.nfev),
              "output_points": int(grid.size), "figures": figures(rows)}
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    (out / "latest.json").write_text(json.dumps(result, indent=2))
    table = markdown(result)
    (out / "latest.md").write_text(table + "\n")
    print(table)
    return 0


def figures(rows):
    """Return the four figures of the targets, from the rows."""
    def row(kind, n=None, rtol=None):
        return next(r for r in rows if r["kind"] == kind
                    and (n is None or r["N"] == n)
                    and (rtol is None or r["rtol"] == rtol))
    paper = row("d", 1000, TOL_BATCH[0])
    return {
        "paper_batch_runs_per_second": paper["runs_per_second"],
        "paper_batch_runs_per_cpu_second": paper["runs_per_cpu_second"],
        "realistic_batch_runs_per_second": row("e")["runs_per_second"],
        "monte_carlo_speedup_over_loop": row("f")["speedup_over_loop"],
        "fused_direct_over_handwritten": row("c")["over_handwritten"],
    }


def markdown(result):
    """Return the results as a markdown table with the machine."""
    m = result["machine"]
    lines = [
        f"Machine: {m['nproc']} CPUs ({m['cpu_model']}), Python "
        f"{m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, control "
        f"{m['control']}, numba {m['numba']}; load average "
        f"{m['load_average_start'][0]:.1f} at start, "
        f"{m['load_average_end'][0]:.1f} at end; {m['date']}.",
        "",
        f"One run = the paper scenario over T = {result['horizon']:g} s, outputs "
        f"every 0.01 s ({result['output_points']} points); (e), (f): the "
        f"realistic figure eight over 30 s.",
        "",
        "| figure | measured | target |",
        "|---|---:|---:|",
        *[f"| {name} | {value:.3g} | {result['targets'].get(name, '-')} |"
          for name, value in result["figures"].items()],
        "",
        "| path | N | engine | rtol | s (best) | s (median) | CPU s | "
        "runs/s | runs per CPU s | x (b) per run | speed-up over looping "
        "(a) |",
        "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for row in result["rows"]:
        lines.append(
            f"| {row['label']} | {row['N']} | {row['engine'] or '-'} | "
            f"{row['rtol']:.0e} | {row['seconds']:.4f} | "
            f"{row['seconds_median']:.4f} | {row['cpu_seconds']:.4f} | "
            f"{row['runs_per_second']:.1f} | "
            f"{row['runs_per_cpu_second']:.1f} | "
            f"{row['over_handwritten']:.3f} | "
            f"{row['speedup_over_loop']:.1f} |")
    if result.get("cold_compile"):
        lines += ["", "(g) Cold compile per loop structure (fresh process, "
                  "empty caches; a batch of 2 runs over 1 s):", "",
                  "| structure | compiled (s) | import s | first call s | "
                  "second call s |", "|---|---|---:|---:|---:|"]
        for row in result["cold_compile"]:
            parts = ", ".join(f"{entry} {seconds:.1f}" for entry, seconds
                              in row["compile_seconds"].items()) or "-"
            lines.append(f"| {row['structure']} | {parts} | "
                         f"{row['import_seconds']:.2f} | "
                         f"{row['first_call_seconds']:.1f} | "
                         f"{row['second_call_seconds']:.3f} |")
    lines += ["", "Profile of one fused simulation (share of total time):",
              "", "| function | calls | own time | with callees |",
              "|---|---:|---:|---:|"]
    for row in result["fused_profile"]:
        lines.append(f"| `{row['function']}` | {row['calls']} | "
                     f"{100 * row['tottime_share']:.0f}% | "
                     f"{100 * row['cumtime_share']:.0f}% |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
