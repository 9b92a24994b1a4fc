"""The file of a checkpoint: its rows, its fingerprint, atomic writes.

A CSV checkpoint's first line is `HEADER` followed by JSON holding the
fingerprint (``{"fingerprint": {...}}``), then the rows as a table; a
Parquet checkpoint holds the same JSON in the frame's ``attrs``. Every
error about the file is a `ValueError` naming its path.
"""

import importlib.util
import json
import os
import pathlib

import pandas as pd

__all__ = ["ERROR_COLUMN", "HEADER", "checkpoint_path", "read_frame",
           "rows_of", "read_fingerprint", "read_checkpoint",
           "check_fingerprint", "write_rows", "as_fingerprint"]

#: Column of the rows of runs that failed: ``'<ExceptionType>: message'``.
ERROR_COLUMN = "error"
#: Start of the first line of a CSV checkpoint, before its JSON.
HEADER = "# mrac_control checkpoint "
#: Key of the fingerprint in the ``attrs`` of a Parquet checkpoint.
_ATTRS_KEY = "mrac_control_checkpoint"


def checkpoint_path(checkpoint):
    """`checkpoint` as a `pathlib.Path` (None stays None), checked."""
    if checkpoint is None:
        return None
    if not isinstance(checkpoint, (str, os.PathLike)):
        raise TypeError(f"checkpoint: expected a file path, got "
                        f"{type(checkpoint).__name__}")
    path = pathlib.Path(checkpoint)
    try:
        exists = path.exists()
    except OSError as exc:                  # e.g. a name too long
        raise ValueError(f"checkpoint: cannot write {str(path)!r} "
                         f"({type(exc).__name__}: {exc.strerror})") from None
    if exists and not path.is_file():
        raise ValueError(f"checkpoint: {str(path)!r} exists and is not a file")
    if not path.parent.is_dir():
        raise ValueError(f"checkpoint: the folder {str(path.parent)!r} does "
                         f"not exist")
    if path.suffix == ".parquet" and importlib.util.find_spec("pyarrow") is None:
        raise ValueError("checkpoint: a .parquet checkpoint needs "
                         "pyarrow; install it or use a .csv file")
    return path


def _corrupt(path, why):
    return ValueError(f"checkpoint: {str(path)!r} is not a readable checkpoint "
                    f"({why}); delete it or pass another path")


def read_frame(path):
    """(fingerprint, frame or None) of an existing checkpoint file."""
    if path.suffix == ".parquet":
        try:
            frame = pd.read_parquet(path)
        except Exception as exc:            # noqa: BLE001 -- any reader error
            raise _corrupt(path, f"{type(exc).__name__}: {exc}") from None
        if _ATTRS_KEY not in frame.attrs:
            raise _corrupt(path, "no fingerprint in its metadata")
        head = frame.attrs[_ATTRS_KEY]
        frame = frame if len(frame.columns) else None
    else:
        try:
            with open(path, encoding="utf-8") as file:
                first = file.readline()
                empty = not file.read(1)
        except UnicodeDecodeError as exc:
            raise _corrupt(path, f"not text: {exc}") from None
        if not first.startswith(HEADER):
            raise _corrupt(path, f"its first line is not the header "
                                 f"{HEADER.strip()!r}")
        head = first[len(HEADER):]
        frame = None
        if not empty:
            try:
                frame = pd.read_csv(path, skiprows=1)
            except (pd.errors.ParserError, pd.errors.EmptyDataError,
                    UnicodeDecodeError, ValueError) as exc:
                raise _corrupt(path, f"{type(exc).__name__}: "
                                     f"{str(exc).strip()}") from None
    try:
        fingerprint = json.loads(head)["fingerprint"]
    except (ValueError, KeyError, TypeError) as exc:
        raise _corrupt(path, f"bad header: {type(exc).__name__}: {exc}") \
            from None
    if not isinstance(fingerprint, dict):
        raise _corrupt(path, "bad header: the fingerprint is not a dict")
    return fingerprint, frame


def rows_of(path, frame):
    if frame is None:
        return []
    if "run" not in frame.columns:
        raise _corrupt(path, "no 'run' column")
    runs = frame["run"]
    if (runs.isna().any() or not pd.api.types.is_numeric_dtype(runs)
            or (runs != runs.round()).any() or runs.duplicated().any()):
        raise _corrupt(path, "its 'run' column does not hold distinct "
                             "integers")
    rows = frame.to_dict(orient="records")
    for row in rows:
        row["run"] = int(row["run"])
        if ERROR_COLUMN in row and not isinstance(row[ERROR_COLUMN], str):
            row[ERROR_COLUMN] = None
    return rows


def read_fingerprint(checkpoint):
    """Return the fingerprint a checkpoint file was written with.

    Raises
    ------
    ValueError
        The file is missing or is not a readable checkpoint (the message
        names the path).
    """
    path = pathlib.Path(checkpoint)
    if not path.is_file():
        raise ValueError(f"checkpoint: {str(path)!r} is not a file")
    return read_frame(path)[0]


def read_checkpoint(checkpoint):
    """Return the rows of a checkpoint file as a list of dicts.

    Missing values (NaN) of the ``error`` column become None; a missing
    file gives no rows.

    Raises
    ------
    ValueError
        The file is not a readable checkpoint (no header line, a table
        pandas cannot parse, no distinct integer ``run`` column); the
        message names the path.
    """
    path = pathlib.Path(checkpoint)
    if not path.exists():
        return []
    return rows_of(path, read_frame(path)[1])


def _shown(value):
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= 60 else text[:57] + "..."


def check_fingerprint(path, stored, wanted):
    """Refuse a checkpoint written for other runs, naming the keys."""
    if stored == wanted:
        return
    diffs = []
    # readable keys first, digests ("runs", "base") last
    keys = sorted(set(stored) | set(wanted),
                  key=lambda k: ("digest" in json.dumps(stored.get(k))
                                 + json.dumps(wanted.get(k)), k))
    for key in keys:
        if stored.get(key) == wanted.get(key):
            continue
        if key not in stored:
            diffs.append(f"{key}: not recorded there, {_shown(wanted[key])} "
                         f"here")
        elif key not in wanted:
            diffs.append(f"{key}: {_shown(stored[key])} there, not given "
                         f"here")
        else:
            diffs.append(f"{key}: {_shown(stored[key])} there, "
                         f"{_shown(wanted[key])} here")
    raise ValueError(f"checkpoint: {str(path)!r} holds the rows of other "
                     f"runs ({'; '.join(diffs)}); its rows are not mixed "
                     f"with these: delete the file or pass another path")


def write_rows(path, rows, fingerprint):
    """Write all rows atomically: a reader never sees half a file.

    A failed write removes its temporary file and leaves `path` as it
    was; the error names the path.
    """
    frame = pd.DataFrame.from_records(rows)
    tmp = path.with_name(path.name + ".tmp")
    try:
        if path.suffix == ".parquet":
            frame.attrs[_ATTRS_KEY] = json.dumps({"fingerprint": fingerprint})
            frame.to_parquet(tmp, index=False)
        else:
            with open(tmp, "w", encoding="utf-8", newline="") as file:
                file.write(HEADER + json.dumps({"fingerprint": fingerprint},
                                               sort_keys=True) + "\n")
                if rows:
                    frame.to_csv(file, index=False)
        os.replace(tmp, path)
    except OSError as exc:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise ValueError(f"checkpoint: cannot write {str(path)!r} "
                         f"({type(exc).__name__}: {exc.strerror or exc})") \
            from exc


def as_fingerprint(fingerprint):
    if fingerprint is None:
        return {}
    if not isinstance(fingerprint, dict):
        raise TypeError(f"fingerprint: expected a dict, got "
                        f"{type(fingerprint).__name__}")
    try:
        # a JSON round trip: what is compared is what the file holds
        return json.loads(json.dumps(fingerprint, sort_keys=True))
    except (TypeError, ValueError) as exc:
        raise TypeError(f"fingerprint: expected JSON values ({exc})") \
            from None
