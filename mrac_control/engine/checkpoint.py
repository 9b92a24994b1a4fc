"""Run chunks of a sweep so that no finished row is ever lost.

`run_chunks` runs a list of chunks (lists of run indices) through a
function that returns one row (a dict with a ``run`` key) per run, and
keeps every finished row:

- in a checkpoint file, rewritten atomically (temporary file, then
  `os.replace`) after each chunk, so that an interrupted sweep (Ctrl-C,
  a crash, a killed job) leaves the rows finished so far, and a second
  call with the same checkpoint skips them;
- a run that raises becomes a row with an ``error`` column (a failing
  chunk is re-run run by run, to find the run that fails);
- a chunk whose process-pool worker died (`BrokenProcessPool`) is
  retried alone in a fresh pool, then its runs are recorded as failed.

A checkpoint knows what it belongs to: `run_chunks` writes the caller's
*fingerprint* (a dict of what determines the rows: the runs, the
horizon, the tolerances, the package version...) into the file, and a
file whose fingerprint differs is refused with a `ValueError` naming
each difference, so that rows of two sweeps are never mixed. A file
that cannot be read as a checkpoint, or a path that cannot be written,
is a `ValueError` naming the path; a failed write leaves no file
behind (the previous checkpoint, if any, is kept as it was).

CSV is the default format: its first line is the header
``# mrac_control checkpoint {json}`` holding the fingerprint (read the
rows with `read_checkpoint`, or ``pandas.read_csv(path, skiprows=1)``).
A ``.parquet`` suffix writes Parquet (needs pyarrow), the fingerprint
in the frame's ``attrs``. CSV stores every value as text: numbers come
back as numbers, tuples as their text.
"""

from concurrent.futures.process import BrokenProcessPool

from .checkpoint_file import (ERROR_COLUMN, HEADER, as_fingerprint,
                              check_fingerprint, checkpoint_path,
                              read_checkpoint, read_fingerprint,
                              read_frame, rows_of, write_rows)

__all__ = ["run_chunks", "read_checkpoint", "read_fingerprint",
           "ERROR_COLUMN", "HEADER"]
def _check_chunks(chunks):
    if isinstance(chunks, (str, bytes)) or not hasattr(chunks, "__iter__"):
        raise TypeError(f"chunks: expected a list of lists of run indices, "
                        f"got {type(chunks).__name__}")
    out, seen = [], set()
    for k, chunk in enumerate(chunks):
        try:
            indices = [int(i) for i in chunk]
        except (TypeError, ValueError):
            raise TypeError(f"chunks[{k}]: expected a list of integer run "
                            f"indices, got {chunk!r}") from None
        if seen.intersection(indices) or len(set(indices)) != len(indices):
            raise ValueError(f"chunks[{k}]: a run index appears twice")
        seen.update(indices)
        out.append(indices)
    return out


def _error_row(run, exc):
    return {"run": run, ERROR_COLUMN: f"{type(exc).__name__}: {exc}"}


class _RowsError(ValueError):
    """`work` broke its contract: a bug to report, not a failed run."""


def _check_rows(rows, indices):
    if not isinstance(rows, list) or not all(isinstance(r, dict)
                                             for r in rows):
        raise _RowsError(f"work: must return a list of dicts, got "
                         f"{type(rows).__name__}")
    got = sorted(int(r["run"]) if "run" in r else -1 for r in rows)
    if got != sorted(indices):
        raise _RowsError(f"work: must return one row with a 'run' key per "
                         f"run index {sorted(indices)}, got runs {got}")
    return rows


class _Runner:
    """Runs chunks in this process or on an executor, one at a time."""

    def __init__(self, work, args, chunk_args, executor):
        self.work, self.args, self.chunk_args = work, args, chunk_args
        self.executor = executor

    def task_args(self, indices):
        extra = () if self.chunk_args is None else tuple(
            self.chunk_args(indices))
        return (indices, *extra, *self.args)

    def submit(self, indices):
        return self.executor.submit(self.work, *self.task_args(indices))

    def call(self, indices):
        """Run one chunk now; exceptions propagate."""
        if self.executor is None:
            return _check_rows(self.work(*self.task_args(indices)), indices)
        return _check_rows(self.submit(indices).result(), indices)

    def fresh_pool(self):
        """Replace a broken process pool with a new one of its size."""
        old = self.executor
        old.shutdown(wait=False, cancel_futures=True)
        workers = getattr(old, "_max_workers", None)
        self.executor = type(old)(max_workers=workers)
        return self.executor


def _isolate(runner, indices):
    """Re-run a failing chunk run by run; a failing run gives an error row."""
    rows = []
    for i in indices:
        try:
            rows.extend(runner.call([i]))
        except (BrokenProcessPool, _RowsError):
            raise
        except Exception as exc:    # noqa: BLE001 -- recorded, not hidden
            rows.append(_error_row(i, exc))
    return rows


def _retry_broken(runner, indices, retries):
    """Retry a chunk whose worker died, alone in fresh pools."""
    for _ in range(retries):
        runner.fresh_pool()
        try:
            return runner.call(indices)
        except BrokenProcessPool:
            continue
        except _RowsError:
            raise
        except Exception:           # noqa: BLE001
            return _isolate(runner, indices)
    runner.fresh_pool()
    return [_error_row(i, BrokenProcessPool(
        f"the worker running this chunk died ({retries + 1} attempts)"))
        for i in indices]


def _pending(chunks, done):
    out = []
    for chunk in chunks:
        todo = [i for i in chunk if i not in done]
        if todo:
            out.append(todo)
    return out


def run_chunks(chunks, work, *args, executor=None, checkpoint=None,
               progress=None, retries=1, chunk_args=None, fingerprint=None):
    """Run chunks of runs, keeping every finished row.

    Parameters
    ----------
    chunks : list of list of int
        Run indices, one list per task; an index may appear once.
    work : callable
        ``work(indices, *chunk_args(indices), *args)`` returns a list of
        dicts, one per run index, each with a ``run`` key. With a process
        pool it must be picklable (a module-level function).
    *args
        Further arguments of every call of `work`.
    executor : concurrent.futures.Executor, optional
        Runs the chunks as tasks; default: in this process, in order.
    checkpoint : str or path-like, optional
        File that holds the finished rows (CSV; Parquet for a
        ``.parquet`` suffix), rewritten atomically after each chunk. If
        it exists, its runs are skipped (delete it, or its error rows,
        to run them again), provided it was written with the same
        `fingerprint`. A new file is written (with no rows) before the
        first chunk runs, so that a path that cannot be written fails at
        once.
    progress : callable, optional
        Called with the number of runs of each finished chunk (e.g.
        ``tqdm.update``).
    retries : int, optional
        Times a chunk whose worker died (`BrokenProcessPool`) is retried
        alone in a fresh pool before its runs are recorded as failed.
        Default 1.
    chunk_args : callable, optional
        ``chunk_args(indices)`` returns the per-chunk leading arguments of
        `work` (e.g. the slices of the run arrays), computed when the
        chunk is submitted.
    fingerprint : dict, optional
        What the rows belong to, as JSON values (str, numbers, bool,
        None, lists, dicts), written into the checkpoint. Resuming from
        a file written with another fingerprint is refused. Default
        None: the empty fingerprint ``{}``.

    Returns
    -------
    list of dict
        One row per run of `chunks` (those of the checkpoint included),
        sorted by run. A run that raised has the ``error`` column
        ``'<ExceptionType>: message'`` and no other values.

    Raises
    ------
    KeyboardInterrupt
        Passed on, after the rows finished so far are in the checkpoint
        (the chunks not started are cancelled).
    ValueError, TypeError
        For bad chunks, checkpoint, retries, fingerprint or rows; for a
        checkpoint written with another fingerprint (the message names
        each differing key, with both values), a checkpoint file that
        cannot be read, or a path that cannot be written (the message
        names the path).
    """
    chunks = _check_chunks(chunks)
    if not callable(work):
        raise TypeError(f"work: expected a callable, got "
                        f"{type(work).__name__}")
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise ValueError(f"retries: expected an integer >= 0, got {retries!r}")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: expected a callable, got "
                        f"{type(progress).__name__}")
    path = checkpoint_path(checkpoint)
    fingerprint = as_fingerprint(fingerprint)
    wanted = {i for chunk in chunks for i in chunk}
    rows = {}
    if path is not None and path.exists():
        stored, frame = read_frame(path)
        check_fingerprint(path, stored, fingerprint)
        rows = {row["run"]: row for row in rows_of(path, frame, stored)
                if row["run"] in wanted}
    elif path is not None:
        write_rows(path, [], fingerprint)
    runner = _Runner(work, args, chunk_args, executor)

    def keep(new_rows, count):
        for row in new_rows:
            rows[int(row["run"])] = row
        if path is not None:
            write_rows(path, [rows[k] for k in sorted(rows)], fingerprint)
        if progress is not None:
            progress(count)

    todo = _pending(chunks, rows)
    if executor is None:
        for indices in todo:
            try:
                new = runner.call(indices)
            except _RowsError:
                raise
            except Exception:       # noqa: BLE001 -- isolated and recorded
                new = _isolate(runner, indices)
            keep(new, len(indices))
    else:
        futures = [(indices, runner.submit(indices)) for indices in todo]
        broken = []
        try:
            for indices, future in futures:
                try:
                    new = _check_rows(future.result(), indices)
                except BrokenProcessPool:
                    broken.append(indices)
                    continue
                except _RowsError:
                    raise
                except Exception:   # noqa: BLE001
                    new = _isolate(runner, indices)
                keep(new, len(indices))
            for indices in broken:
                keep(_retry_broken(runner, indices, retries), len(indices))
        except BaseException:
            for _, future in futures:
                future.cancel()
            raise
        finally:
            if runner.executor is not executor:
                runner.executor.shutdown(wait=False, cancel_futures=True)
    return [rows[k] for k in sorted(rows)]
