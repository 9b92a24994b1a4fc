"""The batch path against the interconnected loop: round-off or global error?

python benchmarks/agreement_error.py (a few minutes: compiles the 20 loop
structures of tests/engine/test_fast_agreement.py). For each case it prints the
largest row-scaled difference of the outputs between

- ``same``: the batch and the loop, both at rtol 1e-10 (atol 1e-12);
- ``default``: the batch at its default rtol (1e-9) and the loop at 1e-10;
- ``batch err``: the batch at 1e-10 against the batch at 1e-12 (its global
  error at 1e-10); ``loop err``: the loop at 1e-10 against the same.

This is the error model behind the tolerances of
``test_batch_agrees_with_the_loop``.
"""

import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))

from test_fast_agreement import CASES, T, TIGHT  # noqa: E402

from mrac_control import twr  # noqa: E402


def distance(actual, desired):
    """Largest difference, each row scaled by its largest magnitude."""
    scale = np.maximum(np.abs(desired).max(axis=-1, keepdims=True), 1e-12)
    return float((np.abs(actual - desired) / scale).max())


def main():
    names = list(CASES)
    loops = {n: twr.simulate(CASES[n][0], horizon=T, controller=CASES[n][1], **TIGHT)
             for n in names}

    def batch(**tolerances):
        return twr.batch.simulate_batch([CASES[n][0] for n in names], horizon=T,
                                   controller=[CASES[n][1] for n in names],
                                   **tolerances)

    same, default = batch(**TIGHT), batch()
    tighter = batch(rtol=1e-12, atol=1e-14)
    print(f"{'case':22s} {'same':>8s} {'default':>8s} {'batch err':>9s} "
          f"{'loop err':>9s}")
    for i, name in enumerate(names):
        loop = loops[name].outputs
        best = tighter.response(i).outputs
        print(f"{name:22s} {distance(same.response(i).outputs, loop):8.1e} "
              f"{distance(default.response(i).outputs, loop):8.1e} "
              f"{distance(same.response(i).outputs, best):9.1e} "
              f"{distance(loop, best):9.1e}")


if __name__ == "__main__":
    main()
