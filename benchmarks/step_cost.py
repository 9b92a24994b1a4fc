"""Cost of one `twr.TrackingController.step` in plain Python.

    python benchmarks/step_cost.py [--steps N] [--repeats R]

Steps the paper's MRAC (Ts = 0.02 s) along the inputs its sampled loop
read in a simulation, so that the gains move as on a robot, and prints
the best and median time per step over the repeats (microseconds), wall
clock and CPU (`time.process_time`, which does not grow when other
programs share the cores), for the Euler and trapezoidal laws and the
LQR and Kanayama baselines. Writes the table to
``results/step_cost.md`` next to this file.
"""

import argparse
import os
import pathlib
import platform
import statistics
import time

from mrac_control import twr

HERE = pathlib.Path(__file__).parent


def per_step(controller, samples, steps, Ts):
    """(wall, CPU) seconds per step over `steps` steps."""
    v = samples.inputs
    n = v.shape[1]
    measured = [tuple(v[0:3, k]) for k in range(n)]
    reference = [tuple(v[3:8, k]) for k in range(n)]
    t0 = float(samples.time[0])
    controller.reset()
    wall, cpu = time.perf_counter(), time.process_time()
    for i in range(steps):
        k = i % n
        # the inputs repeat, the time goes on one sample per step
        controller.step(t0 + i * Ts, measured[k], reference[k])
    return ((time.perf_counter() - wall) / steps,
            (time.process_time() - cpu) / steps)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    scenario, Ts = twr.paper_scenario(), 0.02
    load = os.getloadavg()[0]
    lines = [f"python {platform.python_version()}, {platform.machine()}, "
             f"{os.cpu_count()} CPUs, load average {load:.1f} at start; "
             f"{args.steps} steps x {args.repeats} repeats",
             "| controller | rule | best wall [us/step] | median wall "
             "[us/step] | best CPU [us/step] | median CPU [us/step] |",
             "|:---|:---|---:|---:|---:|---:|"]
    print("\n".join(lines))
    for name, rule in (("mrac", "euler"), ("mrac", "trapezoidal"),
                       ("lqr", None), ("kanayama", None)):
        samples = twr.simulate(scenario, horizon=10.0, controller=name,
                               sample_time=Ts, discretization=rule).samples
        ctrl = twr.TrackingController(scenario, Ts, controller=name,
                                      discretization=rule)
        runs = [per_step(ctrl, samples, args.steps, Ts)
                for _ in range(args.repeats)]
        wall = [w * 1e6 for w, _ in runs]
        cpu = [c * 1e6 for _, c in runs]
        lines.append(f"| {name} | {rule or '-'} | {min(wall):.1f} | "
                     f"{statistics.median(wall):.1f} | {min(cpu):.1f} | "
                     f"{statistics.median(cpu):.1f} |")
        print(lines[-1], flush=True)
    lines[0] += f", load average {os.getloadavg()[0]:.1f} at end"
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "step_cost.md").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
