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
    engine at the batch tolerances (rtol = 1e-9) and at (a)'s, the
    general compiled module and (at rtol 1e-9) the module specialised on
    the runs' structure (``specialise=True``); the Python engine for
    N = 10;
(e) a realistic-robot batch: figure eight, wheel limit (scale), lag
    0.2 s, slip 0.9, noise 2 cm at 10 Hz, a different seed per run,
    N = 1000, general and specialised;
(f) the same realistic Monte Carlo through `twr.sweeps.monte_carlo` against a
    loop of `twr.simulate` over 5 of its runs (each takes about a minute
    at the batch tolerance, rtol = 1e-9);
(g) the cold compile of each loop structure of (d) and (e): a fresh
    process with empty caches (``MRAC_CONTROL_CACHE``, ``NUMBA_CACHE_DIR``)
    runs a batch of 2 runs over 1 s; the compile time is what the engine
    reports on stderr, the first call's time beside it, then a second
    call's (the run itself); general and specialised modules;
(p) with ``--peers``: the paper batch beside its peers (`peers.py`:
    JAX/diffrax, scipy's stacked solve_ivp, numbalsoda when installed)
    on the same perturbed runs, in this process, the package's general
    and specialised paths among them; a peer that is not installed is
    skipped with a message;
(m) with ``--methods``: RK45 against DOP853 on the compiled batch
    (`methods.py`: CPU per paper run at 2,001 and 21 output points,
    N = 100 and 1000, the two methods in turns in this process).

The targets are judged on the best package path at the largest N
(1000): met, or missed by the factor it lacks. Each timing is the best
of a few repeats (the machine is shared; the median is kept in the JSON
too). Writes ``results/latest.json`` and
``results/latest.md`` next to this file and quotes the table in
``README.md`` (between its ``latest.md`` markers); a run with --quick or
--n writes ``results/quick.json`` and ``results/quick.md`` only.

Usage::

    python benchmarks/run.py --peers       # the full run, all of the above
    python benchmarks/run.py --quick --n 1 2 --no-cold-compile --peers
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
from mrac_control.sim.engines import (  # noqa: E402
    BATCH_ATOL, BATCH_RTOL, DEFAULT_ATOL, DEFAULT_RTOL)

T = 20.0
#: Tolerances of twr.simulate (and so of (a), (b), (c)).
TOL_A = (DEFAULT_RTOL, DEFAULT_ATOL)
TOL_BATCH = (BATCH_RTOL, BATCH_ATOL)
__all__ = ["main", "machine", "markdown", "timed", "interleaved",
           "realistic_base", "cold_compile", "verdict", "peer_table"]

#: The issue's targets.
TARGETS = {"paper_batch_runs_per_second": 3000,
           "realistic_batch_runs_per_second": 500,
           "monte_carlo_speedup_over_loop": 200,
           "fused_direct_over_handwritten": 1.2}
#: Targets met by a value at most the target (the others: at least).
AT_MOST = {"fused_direct_over_handwritten"}
#: The batch sizes of (d) and of the peers; (e) and (f) take the largest.
N_VALUES = (1, 100, 1000)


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


_PAPER_2 = "runs = [twr.paper_scenario()] * 2"
_REAL_2 = ("from run import realistic_base\n"
           "real = realistic_base()\n"
           "runs = [real.replace(robot=real.robot.replace("
           "noise_seed=s)) for s in range(2)]")
#: (g): loop structure -> (the batch of 2 runs that compiles it, whether
#: the module is specialised on it).
COLD_STRUCTURES = {
    "paper (d)": (_PAPER_2, False),
    "paper (d), specialised": (_PAPER_2, True),
    "realistic (e)": (_REAL_2, False),
    "realistic (e), specialised": (_REAL_2, True),
}

_COLD = """
import sys, time
sys.path.insert(0, {here!r})
start = time.perf_counter()
from mrac_control import twr
imported = time.perf_counter() - start
{runs}
start = time.perf_counter()
twr.batch.simulate_batch(runs, horizon=1.0, specialise={special})
first = time.perf_counter() - start
start = time.perf_counter()
twr.batch.simulate_batch(runs, horizon=1.0, specialise={special})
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
    for name, (runs, special) in (structures or COLD_STRUCTURES).items():
        with tempfile.TemporaryDirectory() as tmp:
            env = {**os.environ, "MRAC_CONTROL_CACHE": f"{tmp}/mc",
                   "NUMBA_CACHE_DIR": f"{tmp}/numba"}
            done = subprocess.run(
                [sys.executable, "-c", _COLD.format(
                    here=str(HERE), runs=runs, special=special)],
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
                        help="fewer repeats (writes results/quick.*)")
    parser.add_argument("--no-cold-compile", action="store_true",
                        dest="no_cold", help="skip (g), the cold compiles")
    parser.add_argument("--peers", action="store_true",
                        help="also (p), the peers (peers.py) in this run")
    parser.add_argument("--methods", action="store_true",
                        help="also (m), RK45 against DOP853 (methods.py)")
    parser.add_argument("--n", type=int, nargs="+", default=None,
                        metavar="N", help="batch sizes of (d) and (p) "
                        f"(default {' '.join(map(str, N_VALUES))}); (e), "
                        "(f) take the largest (writes results/quick.*)")
    args = parser.parse_args(argv)
    if args.n is not None and min(args.n) < 1:
        parser.error("--n: batch sizes must be at least 1")
    n_values = tuple(args.n or N_VALUES)
    n_real = max(n_values)
    final = not args.quick and args.n is None
    repeat = 1 if args.quick else 3

    scenario = twr.paper_scenario()
    checked = scenario.check()
    _, x0 = twr.build_loop(scenario)
    grid = twr.time_points(scenario, T)
    real = realistic_base()
    real_runs = [real.replace(robot=real.robot.replace(noise_seed=s))
                 for s in range(n_real)]
    info = machine()
    # (g) first, before this process loads the cores with its own work
    cold = [] if args.no_cold else cold_compile()

    # Warm-up: imports, numba's cache (compiles a loop once per machine).
    twr.simulate(scenario, horizon=1.0)
    twr.batch.simulate_fused(scenario, horizon=1.0)
    for special in (False, True):
        twr.batch.simulate_batch([scenario] * 2, horizon=1.0, specialise=special)
        twr.batch.simulate_batch(real_runs[:2], horizon=1.0, specialise=special)
    twr.sweeps.monte_carlo(4, real, seed=0, horizon=1.0, progress=False)

    rows = []

    def record(label, kind, times, n=1, engine=None, tol=TOL_A):
        wall, cpu = times
        rows.append({"label": label, "kind": kind, "N": n, "engine": engine,
                     "rtol": tol[0], "atol": tol[1], "seconds": min(wall),
                     "seconds_median": statistics.median(wall),
                     "cpu_seconds": min(cpu), "repeats": len(wall)})

    def reps(n):
        return 3 * repeat if n <= 10 else repeat if n <= 100 else \
            max(1, repeat - 1)

    record("(a) interconnected loop", "a",
           timed(lambda: twr.simulate(scenario, horizon=T), repeat))
    funcs = [lambda: solve_paper(checked, x0, grid, *TOL_A),
             lambda: twr.batch.simulate_fused(scenario, horizon=T),
             lambda: twr.batch.simulate_fused(scenario, horizon=T,
                                              engine="python")]
    times = interleaved(funcs, 4 * repeat)
    record("(b) hand-written rhs + solve_ivp", "b", times[0])
    record("(c) fused loop, direct solve_ivp driver", "c", times[1],
           engine="compiled" if numba_available() else "generated")
    record("(c) fused loop, input_output_response driver", "c_ioresp",
           times[2], engine="python")
    for tol, specials in ((TOL_BATCH, (False, True)), (TOL_A, (False,))):
        for n in n_values:
            runs = [scenario] * n
            for special in specials:
                record("(d) paper batch" + (", specialised" if special
                                            else ""),
                       "d_special" if special else "d", timed(
                    lambda: twr.batch.simulate_batch(
                        runs, horizon=T, rtol=tol[0], atol=tol[1],
                        specialise=special), reps(n)),
                    n=n, engine="compiled_dopri", tol=tol)
    record("(d) paper batch, Python engine", "d_python", timed(
        lambda: twr.batch.simulate_batch([scenario] * 10, horizon=T,
                                         engine="generated"),
        1), n=10, engine="generated", tol=TOL_BATCH)
    for special in (False, True):
        record("(e) realistic batch (figure eight, all effects)"
               + (", specialised" if special else ""),
               "e_special" if special else "e", timed(
                   lambda: twr.batch.simulate_batch(real_runs,
                                                    specialise=special),
                   max(1, repeat - 1)), n=n_real, engine="compiled_dopri",
               tol=TOL_BATCH)
    record("(f) realistic monte_carlo with metrics", "f", timed(
        lambda: twr.sweeps.monte_carlo(n_real, real, seed=0, progress=False),
        max(1, repeat - 1)), n=n_real, engine="compiled_dopri",
        tol=TOL_BATCH)
    n_loop = min(5, n_real)
    record("(f0) loop of twr.simulate on the realistic runs", "f0", timed(
        lambda: [twr.simulate(run, rtol=TOL_BATCH[0], atol=TOL_BATCH[1])
                 for run in real_runs[:n_loop]], 1), n=n_loop, tol=TOL_BATCH)

    a = next(r for r in rows if r["kind"] == "a")["seconds"]
    b = next(r for r in rows if r["kind"] == "b")["seconds"]
    f0 = next(r for r in rows if r["kind"] == "f0")
    for row in rows:
        row["runs_per_second"] = row["N"] / row["seconds"]
        row["runs_per_cpu_second"] = row["N"] / row["cpu_seconds"]
        row["over_handwritten"] = row["seconds"] / row["N"] / b
        row["speedup_over_loop"] = row["N"] * a / row["seconds"]
    for row in rows:
        if row["kind"] in ("e", "e_special", "f"):
            row["speedup_over_loop"] = (f0["seconds"] / f0["N"]
                                        / (row["seconds"] / row["N"]))

    peers = run_peers(n_values) if args.peers else None
    methods = run_methods(n_values, repeat) if args.methods else None
    profile = profile_fused(scenario)
    solution = solve_paper(checked, x0, grid, *TOL_A)
    info["load_average_end"] = os.getloadavg()
    result = {"machine": info, "horizon": T, "targets": TARGETS, "rows": rows,
              "fused_profile": profile, "cold_compile": cold,
              "rhs_evaluations": int(solution.nfev),
              "output_points": int(grid.size), "n_values": list(n_values),
              "figures": figures(rows, max(n_values)), "peers": peers,
              "methods": methods}
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    stem = "latest" if final else "quick"
    (out / f"{stem}.json").write_text(json.dumps(result, indent=2))
    table = markdown(result)
    (out / f"{stem}.md").write_text(table + "\n")
    if final:
        quote_in_readme(table)
    print(table)
    return 0


def run_peers(n_values):
    """(p): `peers.measure` in this process; None without its module.

    Returns the peers' rows and description, and the names of the peers
    that are not installed (each said on stderr).
    """
    import peers

    rows, extra = peers.measure(n_values, cold=False)
    missing = [name for name in peers.SOLVERS
               if not any(row["solver"] == name for row in rows)]
    for name in missing:
        print(f"run.py: peer {name!r} skipped: not installed "
              "(pip install -e .[bench]; numbalsoda needs gfortran)",
              file=sys.stderr)
    return {"rows": rows, "info": peers.describe(extra, {})["versions"],
            "settings": extra, "missing": missing}


def run_methods(n_values, repeat):
    """(m): `methods.measure` in this process (N of at least 100)."""
    import methods

    sizes = tuple(n for n in n_values if n >= 100) or (max(n_values),)
    return methods.measure(sizes, rounds=max(2, repeat))


def quote_in_readme(table):
    """Put `table` between the ``latest.md`` markers of README.md."""
    readme = HERE / "README.md"
    text = readme.read_text()
    begin, end = "<!-- latest.md: begin -->", "<!-- latest.md: end -->"
    if begin in text and end in text:
        head, rest = text.split(begin, 1)
        readme.write_text(f"{head}{begin}\n\n{table}\n\n{end}"
                          f"{rest.split(end, 1)[1]}")


def figures(rows, n):
    """Return the figures of the targets, from the rows.

    The batch figures are the best package path (general or specialised
    module) at N = `n`; each comes with the path it was measured on.
    """
    def best(kinds, n=None, rtol=None):
        return max((r for r in rows if r["kind"] in kinds
                    and (n is None or r["N"] == n)
                    and (rtol is None or r["rtol"] == rtol)),
                   key=lambda r: r["runs_per_second"])
    paper = best(("d", "d_special"), n, TOL_BATCH[0])
    realistic = best(("e", "e_special"))
    fused = best(("c",))
    monte_carlo = best(("f",))
    return {
        "paper_batch_runs_per_second": (paper["runs_per_second"],
                                        paper["label"]),
        "paper_batch_runs_per_cpu_second": (paper["runs_per_cpu_second"],
                                            paper["label"]),
        "realistic_batch_runs_per_second": (realistic["runs_per_second"],
                                            realistic["label"]),
        "monte_carlo_speedup_over_loop": (monte_carlo["speedup_over_loop"],
                                          monte_carlo["label"]),
        "fused_direct_over_handwritten": (fused["over_handwritten"],
                                          fused["label"]),
    }


def verdict(name, value, target):
    """Return 'met (x1.3)' or 'missed by 3.1x' for a figure and its target."""
    if target is None:
        return "-"
    ratio = target / value if name in AT_MOST else value / target
    if ratio >= 1:
        return f"met ({ratio:.2f}x)"
    short = 1 / ratio
    return f"**missed by {short:.{3 if short < 1.1 else 1}f}x**"


def peer_table(peers, cold):
    """Return the lines of the combined table of (p) (package and peers)."""
    import peers as peers_module

    rows = peers["rows"]
    n_values = sorted({r["N"] for r in rows})
    package = [r for r in rows if r["solver"].startswith("package")]
    best = {n: max(r["runs_per_second"] for r in package if r["N"] == n)
            for n in n_values}
    best_cpu = {n: max(r["runs_per_cpu_second"] for r in package
                       if r["N"] == n) for n in n_values}
    cold_s = {bool(c["structure"].endswith("specialised")): c["compile_total"]
              for c in cold if c["structure"].startswith("paper")}
    big = n_values[-1]
    settings = peers["settings"]
    versions = ", ".join(f"{k} {v}" for k, v in peers["info"].items() if v)
    lines = [
        f"(p) The paper batch beside its peers ({versions or 'no peer'}"
        f" installed), in this process: {peers_module.runs_text(settings)}."
        f" \"best package "
        f"x\": the best package path's rate over the row's at N = {big} "
        "(above 1 the package is ahead); the difference is the largest "
        "over all states and output times from the package's general "
        "batch, over all N.",
        "",
        "| solver | compile or trace s | ready s (warm) | "
        + " | ".join(f"runs/s N = {n}" for n in n_values)
        + f" | runs per CPU s N = {big} | best package x (wall) | "
        "best package x (CPU) | max diff from the package |",
        "|---|---:|---:|" + "---:|" * len(n_values) + "---:|---:|---:|---:|",
    ]
    for name in dict.fromkeys(r["solver"] for r in rows):
        mine = {r["N"]: r for r in rows if r["solver"] == name}
        if name.startswith("package"):
            first = cold_s.get("specialised" in name)
            compile_s = "-" if first is None else f"{first:.1f} (cold, (g))"
        else:
            compile_s = f"{max(r['compile_s'] for r in mine.values()):.2f}"
        ready = min(r["compile_s"] for r in mine.values())
        rates = " | ".join(f"{mine[n]['runs_per_second']:,.1f}"
                           if n in mine else "-" for n in n_values)
        last = mine[big]
        lines.append(
            f"| {name} | {compile_s} | {ready:.2f} | {rates} | "
            f"{last['runs_per_cpu_second']:,.1f} | "
            f"{best[big] / last['runs_per_second']:.2f} | "
            f"{best_cpu[big] / last['runs_per_cpu_second']:.2f} | "
            f"{max(r['max_state_diff'] for r in mine.values()):.1e} |")
    if peers["missing"]:
        lines += ["", "Not installed, skipped: "
                  + ", ".join(peers["missing"]) + "."]
    lines += ["", "Peers' compile: jax traces and compiles per batch shape "
              "(the largest over N), numbalsoda's numba code at the first "
              "N; neither keeps a disk cache here. The package's first "
              "compile is (g)'s, on empty caches; \"ready\" is the "
              "least over N of loading its compiled loop from the disk "
              "cache."]
    return lines


def markdown(result):
    """Return the results as a markdown table with the machine."""
    m = result["machine"]
    n = max(result["n_values"])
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
        f"Against the targets (batch figures: the best package path at "
        f"N = {n}, rtol 1e-9):",
        "",
        "| figure | measured | on | target | |",
        "|---|---:|---|---:|---|",
    ]
    for name, (value, label) in result["figures"].items():
        target = result["targets"].get(name)
        bound = "-" if target is None else \
            f"{'<=' if name in AT_MOST else '>='} {target:g}"
        lines.append(f"| {name} | {value:.3g} | {label} | {bound} | "
                     f"{verdict(name, value, target)} |")
    if result.get("peers"):
        lines += ["", *peer_table(result["peers"], result["cold_compile"])]
    else:
        lines += ["", "(p) The peers were not run (`--peers`)."]
    lines += [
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
    if result.get("methods"):
        import methods

        table = methods.markdown(result["methods"], {
            "machine": m, "horizon": result["horizon"],
            "load_average_end": m["load_average_end"]})
        lines += ["", "(m) RK45 against DOP853 on the compiled batch "
                      "(`methods.py`):", "", *table.splitlines()[2:]]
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
