#!/usr/bin/env python
"""What a batch call costs besides its stepping (CPU, in this process).

For the paper's scenario (perturbed starts, 30 s, the batch tolerances)
on the compiled integrator, with the loop compiled and its build cached
by an earlier call, prints per run:

- the whole `twr.batch.simulate_batch` call;
- its stepping (the engine's `integrate_group`);
- building the runs (`group_runs`: checks, initial states, input tables,
  parameter vectors);

at N = 1 (the ratio of the call to its stepping) and N = 1000 (building
per run). Each figure is the best of ``--repeats``. CPU time
(`time.process_time`) of this process: numba's threads count, the
machine's other programs do not.

Usage::

    python benchmarks/call_overhead.py [--repeats R]
"""

import argparse
import time

import numpy as np

from mrac_control import twr
from mrac_control.twr.batch import _runs, simulate as batch_module

HORIZON = 30.0


def _runs_of(n, seed=0):
    rng = np.random.default_rng(seed)
    base = twr.paper_scenario()
    return [base.replace(posture_a=(rng.uniform(0, 1), rng.uniform(2.5, 3.5),
                                    rng.uniform(0, 3))) for _ in range(n)]


def _timed(module, name, spent):
    real = getattr(module, name)

    def wrapper(*args, **kwargs):
        start = time.process_time()
        try:
            return real(*args, **kwargs)
        finally:
            spent[name] += time.process_time() - start
    setattr(module, name, wrapper)


def measure(n, repeats):
    """Best (call, stepping, building) CPU seconds per run of N runs."""
    runs = _runs_of(n)
    best = None
    for _ in range(repeats):
        spent = {"integrate_group": 0.0, "group_runs": 0.0}
        saved = batch_module.integrate_group, batch_module.group_runs
        _timed(batch_module, "integrate_group", spent)
        _timed(batch_module, "group_runs", spent)
        try:
            start = time.process_time()
            twr.batch.simulate_batch(runs, horizon=HORIZON)
            call = time.process_time() - start
        finally:
            batch_module.integrate_group, batch_module.group_runs = saved
        row = (call / n, spent["integrate_group"] / n,
               spent["group_runs"] / n)
        best = row if best is None or row[0] < best[0] else best
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    twr.batch.simulate_batch(_runs_of(8), horizon=HORIZON)     # compile
    cached = len(getattr(_runs, "_BUILT", ()))
    print(f"built loops cached: {cached}")
    for n in (1, 1000):
        call, stepping, building = measure(n, args.repeats if n == 1 else 2)
        print(f"N = {n:4d}: call {1e3 * call:.3f} ms per run, stepping "
              f"{1e3 * stepping:.3f} ms, building {1e3 * building:.3f} ms; "
              f"call / stepping {call / stepping:.2f}")


if __name__ == "__main__":
    main()
