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
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.engine.checkpoint import (HEADER, read_checkpoint,
                                            read_fingerprint, run_chunks)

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


def test_an_interrupt_cancels_the_chunks_not_yet_started():
    # one worker thread: chunk 0 runs, then chunk 1 starts and waits in
    # the worker until after the interrupt (raised by the progress
    # callback of chunk 0 once chunk 1 runs), so chunks 2 and 3 are still
    # pending then and must never run
    import threading
    from concurrent.futures import ThreadPoolExecutor

    started, release, calls = threading.Event(), threading.Event(), []

    def work(indices):
        calls.append(indices[0])
        if indices[0] == 3:
            started.set()
            release.wait(10.0)
        return square(indices)

    def progress(count):
        started.wait(10.0)              # chunk 1 is running now
        raise KeyboardInterrupt

    with ThreadPoolExecutor(max_workers=1) as executor:
        with pytest.raises(KeyboardInterrupt):
            run_chunks(CHUNKS, work, executor=executor, progress=progress)
        release.set()
    assert calls == [0, 3]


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
    (tmp_path / "x.csv").write_text(HEADER + '{"fingerprint": {}}\na,b\n1,2\n')
    with pytest.raises(ValueError, match="^checkpoint: .*\\(no 'run' column"):
        run_chunks(CHUNKS, square, checkpoint=tmp_path / "x.csv")


def test_monte_carlo_checkpoint_resumes_to_the_same_frame(tmp_path,
                                                          monkeypatch):
    path = tmp_path / "mc.csv"
    full = twr.sweeps.monte_carlo(6, seed=3, horizon=1.0, chunk_size=2)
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
        twr.sweeps.monte_carlo(6, seed=3, horizon=1.0, chunk_size=2, checkpoint=path)
    assert sorted(r["run"] for r in read_checkpoint(path)) == [0, 1]
    calls.clear()
    interrupt.append(False)
    resumed = twr.sweeps.monte_carlo(6, seed=3, horizon=1.0, chunk_size=2,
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
    frame = twr.sweeps.sweep({"heading_offset": [-0.5, 0.0, 0.5]}, horizon=1.0)
    assert list(frame["run"]) == [0, 1, 2]
    assert frame["error"].iloc[1] == "FloatingPointError: overflow in run 1"
    assert np.isnan(frame["final_position"].iloc[1])
    assert not frame["settled"].iloc[1]
    assert frame["final_position"].iloc[[0, 2]].notna().all()


# --- a checkpoint knows its sweep (issue 20, item 5) ------------------------

def test_a_checkpoint_of_another_fingerprint_is_refused_naming_the_keys(
        tmp_path):
    path = tmp_path / "rows.csv"
    run_chunks(CHUNKS[:1], square, checkpoint=path,
               fingerprint={"seed": 0, "T": 2.0, "kind": "toy"})
    assert read_fingerprint(path) == {"seed": 0, "T": 2.0, "kind": "toy"}
    before = path.read_text()
    called = []

    def spy(indices):
        called.append(indices)
        return square(indices)

    with pytest.raises(ValueError) as info:
        run_chunks(CHUNKS, spy, checkpoint=path,
                   fingerprint={"seed": 1, "T": 3.0, "kind": "toy"})
    message = str(info.value)
    assert message.startswith(f"checkpoint: {str(path)!r} holds the rows of "
                              f"other runs")
    assert "T: 2.0 there, 3.0 here; seed: 0 there, 1 here" in message
    assert "kind" not in message
    assert called == [] and path.read_text() == before    # nothing mixed
    # no fingerprint, or a key more, differs too
    with pytest.raises(ValueError, match="seed: 0 there, not given here"):
        run_chunks(CHUNKS, spy, checkpoint=path)
    with pytest.raises(ValueError, match='extra: not recorded there, "x"'):
        run_chunks(CHUNKS, spy, checkpoint=path, fingerprint={
            "seed": 0, "T": 2.0, "kind": "toy", "extra": "x"})
    # the same fingerprint resumes: only the runs not in the file run
    rows = run_chunks(CHUNKS, spy, checkpoint=path,
                      fingerprint={"kind": "toy", "T": 2.0, "seed": 0})
    assert called == [[3, 4, 5], [6, 7, 8], [9]]
    assert_rows(rows, range(10))


@pytest.mark.parametrize("text, why", [
    ("", "first line is not the header"),
    ("run,value\n0,0\n", "first line is not the header"),
    (HEADER + "{not json\nrun,value\n0,0\n", "bad header"),
    (HEADER + '{"fingerprint": 3}\n', "the fingerprint is not a dict"),
    (HEADER + '{"fingerprint": {}}\nrun,value\n0,0\n1,1,7,8\n',
     "ParserError"),
    (HEADER + '{"fingerprint": {}}\nrun,value\n0,0\n0,0\n', "distinct"),
    (HEADER + '{"fingerprint": {}}\nrun,value\nzero,0\n', "distinct"),
], ids=["empty", "no-header", "bad-json", "not-a-dict", "ragged-table",
        "duplicate-run", "text-run"])
def test_a_corrupted_checkpoint_names_its_path(tmp_path, text, why):
    path = tmp_path / "rows.csv"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        run_chunks(CHUNKS, square, checkpoint=path)
    assert str(info.value).startswith(
        f"checkpoint: {str(path)!r} is not a readable checkpoint")
    assert why in str(info.value)
    assert path.read_text() == text                       # left as it was
    with pytest.raises(ValueError, match="is not a readable checkpoint"):
        read_checkpoint(path)


def test_a_binary_checkpoint_names_its_path(tmp_path):
    path = tmp_path / "rows.csv"
    path.write_bytes(bytes(range(128, 256)) * 4)
    with pytest.raises(ValueError, match="is not a readable checkpoint "
                                         "\\(not text"):
        run_chunks(CHUNKS, square, checkpoint=path)


def test_an_unwritable_checkpoint_fails_before_any_run_and_leaves_no_file(
        tmp_path):
    path = tmp_path / ("x" * 300 + ".csv")            # name too long
    called = []
    with pytest.raises(ValueError) as info:
        run_chunks(CHUNKS, lambda idx: called.append(idx) or square(idx),
                   checkpoint=path)
    assert str(info.value).startswith(f"checkpoint: cannot write "
                                      f"{str(path)!r}")
    assert called == [] and list(tmp_path.iterdir()) == []


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="root writes into a read-only folder")
def test_a_checkpoint_in_a_read_only_folder_names_its_path(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        with pytest.raises(ValueError, match="^checkpoint: cannot write"):
            run_chunks(CHUNKS, square, checkpoint=folder / "rows.csv")
        assert list(folder.iterdir()) == []
    finally:
        folder.chmod(0o700)


def test_a_failed_write_keeps_the_last_checkpoint_and_no_partial_file(
        tmp_path, monkeypatch):
    path = tmp_path / "rows.csv"
    from mrac_control.engine import checkpoint_file
    real, calls = checkpoint_file.os.replace, []

    def disk_full(src, dst):
        calls.append(dst)
        if len(calls) == 3:         # the header, chunk 1, then chunk 2 fails
            raise OSError(28, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(checkpoint_file.os, "replace", disk_full)
    with pytest.raises(ValueError, match="^checkpoint: cannot write .*No "
                                         "space left on device"):
        run_chunks(CHUNKS, square, checkpoint=path)
    assert [p.name for p in tmp_path.iterdir()] == ["rows.csv"]  # no .tmp
    assert_rows(read_checkpoint(path), range(3))


def test_a_bad_fingerprint_names_itself():
    with pytest.raises(TypeError, match="^fingerprint: expected a dict"):
        run_chunks(CHUNKS, square, fingerprint=[1])
    with pytest.raises(TypeError, match="^fingerprint: expected JSON"):
        run_chunks(CHUNKS, square, fingerprint={"f": object()})


def test_monte_carlo_with_another_seed_refuses_the_checkpoint(tmp_path):
    # the repro: seed 1 on seed 0's file gave seed 0's results
    ck = tmp_path / "ck.csv"
    seed0 = twr.sweeps.monte_carlo(4, seed=0, horizon=2, checkpoint=ck)
    before = ck.read_text()
    with pytest.raises(ValueError, match="seed: 0 there, 1 here") as info:
        twr.sweeps.monte_carlo(4, seed=1, horizon=2, checkpoint=ck)
    assert str(ck) in str(info.value)
    assert ck.read_text() == before
    fresh = twr.sweeps.monte_carlo(4, seed=1, horizon=2,
                                   checkpoint=tmp_path / "new.csv")
    alone = twr.sweeps.monte_carlo(4, seed=1, horizon=2)
    np.testing.assert_array_equal(fresh["final_position"],
                                  alone["final_position"])
    np.testing.assert_array_equal(fresh["dx_a"], alone["dx_a"])
    assert not np.allclose(fresh["final_position"], seed0["final_position"])
    # the same call resumes from the file (chunking may change)
    again = twr.sweeps.monte_carlo(4, seed=0, horizon=2, checkpoint=ck,
                                   chunk_size=1)
    np.testing.assert_array_equal(again["final_position"],
                                  seed0["final_position"])


@pytest.mark.parametrize("change, key", [
    ({"n": 5}, "n: 4 there, 5 here"),
    ({"ranges": {"dx_a": (-1.0, 1.0)}}, "ranges:"),
    ({"seed": None}, "seed: 0 there"),
    ({"horizon": 1.5}, "horizon: 1.0 there, 1.5 here"),
    ({"controller": "lqr"}, 'controller: "mrac" there, "lqr" here'),
    ({"rtol": 1e-6}, "rtol: 1e-09 there, 1e-06 here"),
    ({"band": 0.1}, "band: 0.05 there, 0.1 here"),
    ({"guards": mc.Guards(max_steps=5000)},
     "max_steps: 10000.0 there, 5000.0 here"),
    ({"guards": mc.Guards(bounds={"x_e": 5.0})}, "bounds: {} there, "),
    ({"base": twr.paper_scenario().replace(u_b=1.5)}, "base: "),
], ids=["n", "ranges", "seed-None", "horizon", "controller", "rtol", "band",
        "max_steps", "bounds", "base"])
def test_monte_carlo_refuses_a_checkpoint_of_other_options(tmp_path, change,
                                                           key):
    ck = tmp_path / "ck.csv"
    options = dict(n=4, seed=0, horizon=1.0)
    twr.sweeps.monte_carlo(**options, checkpoint=ck)
    with pytest.raises(ValueError, match="holds the rows of other runs") \
            as info:
        twr.sweeps.monte_carlo(**{**options, **change}, checkpoint=ck)
    assert key in str(info.value)


def test_sweep_refuses_another_grid_and_resumes_the_same(tmp_path,
                                                         monkeypatch):
    ck = tmp_path / "grid.csv"
    grid = {"heading_offset": [-0.5, 0.5]}
    first = twr.sweeps.sweep(grid, horizon=1.0, checkpoint=ck)
    with pytest.raises(ValueError, match='grid: {"heading_offset": '
                                         '\\[-0.5, 0.5\\]} there, '
                                         '{"heading_offset": \\[-0.5, 0.25'):
        twr.sweeps.sweep({"heading_offset": [-0.5, 0.25]}, horizon=1.0,
                         checkpoint=ck)
    with pytest.raises(ValueError, match='controller: "mrac" there, '
                                         '"kanayama" here'):
        twr.sweeps.sweep(grid, horizon=1.0, controller="kanayama", checkpoint=ck)
    from mrac_control.twr.sweeps import grid as sweeps
    def unexpected(*args):
        raise AssertionError("a run of the checkpoint was run again")

    monkeypatch.setattr(sweeps, "_chunk_rows", unexpected)
    again = twr.sweeps.sweep(grid, horizon=1.0, checkpoint=ck)
    np.testing.assert_array_equal(again["final_position"],
                                  first["final_position"])


# --- issue 30, item 7: the file says what it holds ---------------------------

@pytest.mark.parametrize("name, what", [("ck.json", "the suffix '.json'"),
                                        ("ck", "no suffix")])
def test_a_checkpoint_named_for_another_format_is_refused(tmp_path, name,
                                                          what):
    called = []
    with pytest.raises(ValueError, match=f"^checkpoint: .*{name}' has {what}, "
                                         f"but a checkpoint is written as CSV"):
        run_chunks(CHUNKS, lambda idx: called.append(idx) or square(idx),
                   checkpoint=tmp_path / name)
    assert called == [] and list(tmp_path.iterdir()) == []


def test_a_metric_edited_by_hand_is_refused(tmp_path):
    path = tmp_path / "rows.csv"
    run_chunks(CHUNKS, square, checkpoint=path, fingerprint={"kind": "toy"})
    header, columns, *rows = path.read_text().splitlines()
    names = columns.split(",")
    assert "row_digest" in names and "row_digest" not in read_checkpoint(
        path)[0]
    # run 3's value is 9; a hand edit makes it 10
    cells = rows[3].split(",")
    assert cells[names.index("value")] in ("9", "9.0")
    cells[names.index("value")] = "10"
    edited = [header, columns, *rows[:3], ",".join(cells), *rows[4:]]
    path.write_text("\n".join(edited) + "\n")
    with pytest.raises(ValueError, match="^checkpoint: .*: the row of run 3 "
                                         "does not match its checksum"):
        read_checkpoint(path)
    with pytest.raises(ValueError, match="the row of run 3"):
        run_chunks(CHUNKS, square, checkpoint=path,
                   fingerprint={"kind": "toy"})
    # a row without its checksum is refused too; a deleted row is re-run
    cells[names.index("row_digest")] = ""
    path.write_text("\n".join([header, columns, *rows[:3], ",".join(cells),
                               *rows[4:]]) + "\n")
    with pytest.raises(ValueError, match="run 3 has no checksum"):
        read_checkpoint(path)
    path.write_text("\n".join([header, columns, *rows[:3], *rows[4:]]) + "\n")
    seen = []
    rows_back = run_chunks(CHUNKS, lambda idx: seen.extend(idx) or square(idx),
                           checkpoint=path, fingerprint={"kind": "toy"})
    assert seen == [3] and rows_back[3]["value"] == 9


def test_rows_copied_from_the_file_of_other_runs_are_refused(tmp_path):
    # the checksum covers the fingerprint: the same rows under another
    # fingerprint do not match
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    run_chunks(CHUNKS, square, checkpoint=a, fingerprint={"T": 1.0})
    run_chunks(CHUNKS, square, checkpoint=b, fingerprint={"T": 2.0})
    rows_a = a.read_text().splitlines()[1:]
    header_b = b.read_text().splitlines()[0]
    b.write_text("\n".join([header_b, *rows_a]) + "\n")
    with pytest.raises(ValueError, match="does not match its checksum"):
        read_checkpoint(b)
