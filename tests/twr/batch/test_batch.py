"""A small batch on the Python engine agrees with single runs."""

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.batch.simulate import simulate_batch

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")


def test_python_batch_matches_single_runs_and_caches_its_outputs():
    s = twr.paper_scenario()
    runs = [s, s.replace(posture_a=(0.0, 3.5, np.pi / 2))]
    batch = simulate_batch(runs, horizon=1.0, engine="generated")
    assert len(batch) == 2 and batch.time[-1] == pytest.approx(1.0)
    x_e = batch.signal("x_e")
    assert x_e.shape == (2, batch.time.size)
    for k, run in enumerate(runs):
        ref = twr.simulate(run, horizon=1.0)
        labels = list(ref.output_labels)
        np.testing.assert_allclose(
            x_e[k], np.interp(batch.time, ref.time,
                              ref.outputs[labels.index("x_e")]), atol=1e-5)
    np.testing.assert_array_equal(batch.signal("x_e"), x_e)   # cached
