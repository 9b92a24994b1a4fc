"""The runs of a batch: each run's own initial state (twr/batch/_runs.py)."""

import numpy as np

from mrac_control import twr


def test_each_run_starts_its_reference_model_at_its_own_xm0():
    # two runs of one loop (x_m(0) is a per-run field) on the Python engine
    base = twr.paper_scenario()
    runs = [base.replace(xm0=(0.1, 0.2, 0.3)), base.replace(xm0=(-1.0, 0.0, 2.0))]
    batch = twr.batch.simulate_batch(runs, horizon=0.1, engine="generated")
    assert len(batch.groups) == 1
    rows = [batch.state_labels.index(f"refmodel_xm[{i}]") for i in range(3)]
    np.testing.assert_array_equal(batch.states[:, rows, 0],
                                  [[0.1, 0.2, 0.3], [-1.0, 0.0, 2.0]])
