"""Sweeps lose nothing (issue 12, item 6).

Each fault is injected into a toy `work` whose rows are known by hand
(run i gives value i**2): a run that raises, a process-pool worker that
dies (``os._exit`` in the worker), an interrupt between chunks. After
each, every finished row is in the result and in the checkpoint exactly
once, and a resumed run skips the finished ones.
"""

import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd
import pytest

from mrac_control import twr
from mrac_control.engine.checkpoint import read_checkpoint, run_chunks

CHUNKS = [[0, 1, 2], [3, 4, 5], [6, 7, 8], [9]]


def square(indices, offset=0):
    return [{"run": i, "value": i ** 2 + offset} for i in indices]


def raising(indices, bad):
    if bad in indices:
        raise ArithmeticError(f"run {bad} failed")
    return square(indices)


def dying(indices, bad, marker):
    # the worker dies on the chunk holding `bad`, every time, or only the
    # first time when `marker` names a file (created on the first death)
    if bad in indices and not (marker and os.path.exists(marker)):
        if marker:
            open(marker, "w").close()
        os._exit(3)
    return square(indices)


class Interrupt:
    """work that raises KeyboardInterrupt on its `at`-th call."""

    def __init__(self, at):
        self.at, self.calls, self.seen = at, 0, []

    def __call__(self, indices):
        self.calls += 1
        if self.calls == self.at:
            raise KeyboardInterrupt
        self.seen.extend(indices)
        return square(indices)


def assert_rows(rows, runs, failed=()):
    assert [r["run"] for r in rows] == sorted(runs)        # exactly once
    for r in rows:
        if r["run"] in failed:
            assert r["error"]
        else:
            assert r["value"] == r["run"] ** 2
            assert not r.get("error")


def test_serial_run_and_checkpoint_match_the_closed_form(tmp_path):
    path = tmp_path / "rows.csv"
    seen = []
    rows = run_chunks(CHUNKS, square, executor=None, checkpoint=path,
                      progress=seen.append)
    assert_rows(rows, range(10))
    assert_rows(read_checkpoint(path), range(10))
    assert seen == [3, 3, 3, 1]


def test_a_run_that_raises_becomes_an_error_row(tmp_path):
    path = tmp_path / "rows.csv"
    rows = run_chunks(CHUNKS, raising, 4, checkpoint=path)
    assert_rows(rows, range(10), failed={4})
    assert rows[4]["error"] == "ArithmeticError: run 4 failed"
    # the other runs of the failing chunk were isolated and kept
    assert [r["value"] for r in rows if r["run"] in (3, 5)] == [9, 25]
    assert_rows(read_checkpoint(path), range(10), failed={4})


def test_an_interrupt_keeps_the_finished_chunks_and_resume_skips_them(
        tmp_path):
    path = tmp_path / "rows.csv"
    work = Interrupt(at=3)
    with pytest.raises(KeyboardInterrupt):
        run_chunks(CHUNKS, work, checkpoint=path)
    assert_rows(read_checkpoint(path), range(6))
    again = Interrupt(at=0)
    rows = run_chunks(CHUNKS, again, checkpoint=path)
    assert again.seen == [6, 7, 8, 9]          # finished runs skipped
    assert_rows(rows, range(10))
    assert_rows(read_checkpoint(path), range(10))


@pytest.fixture
def pool():
    with ProcessPoolExecutor(max_workers=2) as executor:
        yield executor


def test_a_killed_worker_is_retried_once(tmp_path, pool):
    marker = str(tmp_path / "died-once")
    rows = run_chunks(CHUNKS, dying, 7, marker, executor=pool,
                      checkpoint=tmp_path / "rows.csv")
    assert os.path.exists(marker)
    assert_rows(rows, range(10))


def test_a_worker_that_always_dies_fails_only_its_chunk(tmp_path, pool):
    path = tmp_path / "rows.csv"
    rows = run_chunks(CHUNKS, dying, 7, "", executor=pool, checkpoint=path)
    assert_rows(rows, range(10), failed={6, 7, 8})
    assert "BrokenProcessPool" in rows[7]["error"]
    assert_rows(read_checkpoint(path), range(10), failed={6, 7, 8})


def test_an_error_in_a_worker_is_isolated_too(pool):
    rows = run_chunks(CHUNKS, raising, 9, executor=pool)
    assert_rows(rows, range(10), failed={9})


def test_bad_arguments_name_themselves(tmp_path):
    with pytest.raises(ValueError, match="^chunks\\[1\\]: a run index"):
        run_chunks([[0, 1], [1]], square)
    with pytest.raises(TypeError, match="^chunks: expected"):
        run_chunks("abc", square)
    with pytest.raises(TypeError, match="^work: expected a callable"):
        run_chunks(CHUNKS, 3)
    with pytest.raises(ValueError, match="^retries"):
        run_chunks(CHUNKS, square, retries=-1)
    with pytest.raises(ValueError, match="^checkpoint: .* is not a file"):
        run_chunks(CHUNKS, square, checkpoint=tmp_path)
    with pytest.raises(ValueError, match="^work: must return one row"):
        run_chunks([[0, 1]], lambda idx: [{"run": 0}])
    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="^checkpoint: .* has no 'run'"):
        run_chunks(CHUNKS, square, checkpoint=tmp_path / "x.csv")


def test_monte_carlo_checkpoint_resumes_to_the_same_frame(tmp_path,
                                                          monkeypatch):
    path = tmp_path / "mc.csv"
    full = twr.sweeps.monte_carlo(6, seed=3, T=1.0, chunk_size=2)
    # interrupt the second chunk, then resume from the checkpoint
    from mrac_control.twr.sweeps import grid as sweeps
    real, calls, interrupt = sweeps._chunk_rows, [], [True]

    def flaky(indices, *args):
        calls.append(list(indices))
        if len(calls) == 2 and interrupt.pop():
            raise KeyboardInterrupt
        return real(indices, *args)

    monkeypatch.setattr(sweeps, "_chunk_rows", flaky)
    with pytest.raises(KeyboardInterrupt):
        twr.sweeps.monte_carlo(6, seed=3, T=1.0, chunk_size=2, checkpoint=path)
    assert sorted(pd.read_csv(path)["run"]) == [0, 1]
    calls.clear()
    interrupt.append(False)
    resumed = twr.sweeps.monte_carlo(6, seed=3, T=1.0, chunk_size=2,
                               checkpoint=path)
    assert calls == [[2, 3], [4, 5]]
    assert list(resumed["run"]) == list(range(6))
    np.testing.assert_allclose(resumed["final_position"],
                               full["final_position"], rtol=1e-12)
    assert list(resumed["settled"]) == list(full["settled"])


def test_sweep_records_a_failing_run_and_keeps_the_others(monkeypatch):
    from mrac_control.twr.sweeps import grid as sweeps
    real = sweeps._chunk_rows

    def failing(indices, *args):
        if 1 in indices:
            raise FloatingPointError("overflow in run 1")
        return real(indices, *args)

    monkeypatch.setattr(sweeps, "_chunk_rows", failing)
    frame = twr.sweeps.sweep({"heading_offset": [-0.5, 0.0, 0.5]}, T=1.0)
    assert list(frame["run"]) == [0, 1, 2]
    assert frame["error"].iloc[1] == "FloatingPointError: overflow in run 1"
    assert np.isnan(frame["final_position"].iloc[1])
    assert not frame["settled"].iloc[1]
    assert frame["final_position"].iloc[[0, 2]].notna().all()
