#!/usr/bin/env python
"""The uncertainty study's default grid, in this process and on a pool.

Times `twr.studies.uncertainty_study` over its default grid (15 cases)
and controllers (10) on the Python engine (every run by `twr.simulate`)
and on the batch engine, each in this process and on a
``ProcessPoolExecutor`` with one worker per core, and checks that the
rows are the same. The batch engine is warmed up first (its compile is
once per machine, not per study).

Usage::

    python benchmarks/study_executor.py [--engines auto python]
"""

import argparse
import os
import time
from concurrent.futures import ProcessPoolExecutor

import pandas as pd

from mrac_control import twr


def timed(engine, executor=None):
    start = time.perf_counter()
    frame = twr.studies.uncertainty_study(engine=engine, executor=executor)
    return frame, time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--engines", nargs="+", default=["auto", "python"])
    args = parser.parse_args()
    workers = os.cpu_count() or 1
    print(f"| engine | in this process (s) | {workers}-process pool (s) | "
          f"speed-up |\n|---|---:|---:|---:|")
    for engine in args.engines:
        if engine == "auto":
            with ProcessPoolExecutor(workers) as pool:    # compile once
                timed(engine, pool)
            timed(engine)
        serial, alone = timed(engine)
        with ProcessPoolExecutor(workers) as pool:
            pool.submit(int).result()                    # workers started
            pooled, on_pool = timed(engine, pool)
        pd.testing.assert_frame_equal(pooled, serial)
        print(f"| {engine} | {alone:.1f} | {on_pool:.1f} | "
              f"{alone / on_pool:.2f}x |")


if __name__ == "__main__":
    main()
