"""Cost of one `twr.TrackingController.step` in plain Python.

    python benchmarks/step_cost.py [--steps N] [--repeats R]

Steps the paper's MRAC (Ts = 0.02 s) along the inputs its sampled loop
read in a simulation, so that the gains move as on a robot, and prints
the best and median time per step over the repeats (microseconds), for
the Euler and trapezoidal laws and the LQR and Kanayama baselines.
"""

import argparse
import os
import platform
import statistics
import time

import numpy as np

from mrac_control import twr


def per_step(controller, samples, steps):
    v = samples.inputs
    n = v.shape[1]
    measured = [tuple(v[0:3, k]) for k in range(n)]
    reference = [tuple(v[3:8, k]) for k in range(n)]
    # step checks that each call is one sample after the previous one
    times = [i * controller.Ts for i in range(steps)]
    controller.reset()
    start = time.perf_counter()
    for i in range(steps):
        k = i % n
        controller.step(times[i], measured[k], reference[k])
    return (time.perf_counter() - start) / steps


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    scenario, Ts = twr.paper_scenario(), 0.02
    print(f"python {platform.python_version()}, {platform.machine()}, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}; "
          f"{args.steps} steps x {args.repeats} repeats")
    print("| controller | rule | best [us/step] | median [us/step] |")
    print("|:---|:---|---:|---:|")
    for name, rule in (("mrac", "euler"), ("mrac", "trapezoidal"),
                       ("lqr", None), ("kanayama", None)):
        samples = twr.simulate(scenario, T=10.0, controller=name,
                               sample_time=Ts, discretization=rule).samples
        ctrl = twr.TrackingController(scenario, Ts, controller=name,
                                      discretization=rule)
        runs = [per_step(ctrl, samples, args.steps) * 1e6
                for _ in range(args.repeats)]
        print(f"| {name} | {rule or '-'} | {min(runs):.1f} | "
              f"{statistics.median(runs):.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
