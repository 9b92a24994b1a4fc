"""When the compiled batch uses numba's threads."""

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.engine.codegen import LoopCode
from mrac_control.engine.runners import PARALLEL_CHUNK
from mrac_control.twr.simulate import build_loop

pytestmark = pytest.mark.numba


@pytest.mark.parametrize("runs, entry", [
    (1, "integrate_serial"), (PARALLEL_CHUNK, "integrate_serial"),
    (PARALLEL_CHUNK + 1, "integrate_parallel")])
def test_a_batch_of_one_chunk_runs_on_one_thread(runs, entry, monkeypatch):
    # a chunk of PARALLEL_CHUNK runs goes to one thread, so the threaded
    # loop (and its compile) pays only beyond one chunk
    sc = twr.paper_scenario()
    module = LoopCode(build_loop(sc)[0]).module(True)
    calls = []
    for name in ("integrate_serial", "integrate_parallel"):
        original = getattr(module, name)

        def spy(*args, _name=name, _original=original):
            calls.append(_name)
            return _original(*args)
        monkeypatch.setattr(module, name, spy)
    batch = twr.batch.simulate_batch([sc] * runs, horizon=0.5)
    assert calls == [entry]
    # the same run on either loop gives the same numbers
    one = twr.batch.simulate_batch([sc], horizon=0.5).final_position_error[0]
    np.testing.assert_array_equal(batch.final_position_error,
                                  np.full(runs, one))
