"""The file of a checkpoint: its rows, its fingerprint, atomic writes.

A CSV checkpoint's first line is `HEADER` followed by JSON holding the
fingerprint (``{"fingerprint": {...}}``), then the rows as a table; a
Parquet checkpoint holds the same JSON in the frame's ``attrs``. Every
error about the file is a `ValueError` naming its path.

Each row carries a checksum (column `DIGEST_COLUMN`): 16 hex digits of
the SHA-256 of the fingerprint and of the row's values as text
(`row_digest`). A row whose values were edited by hand, or copied from
the file of other runs, no longer matches it and is refused when the
file is read: a checkpoint's rows are results, and a result edited by
hand is not one. (The checksum guards against edits and mix-ups, not
against forgery: anyone can recompute it.)
"""

import hashlib
import importlib.util
import json
import math
import numbers
import os
import pathlib

import numpy as np
import pandas as pd

__all__ = ["ERROR_COLUMN", "HEADER", "SUFFIXES", "DIGEST_COLUMN",
           "checkpoint_path", "read_frame", "rows_of", "read_fingerprint",
           "read_checkpoint", "check_fingerprint", "write_rows",
           "as_fingerprint", "row_digest"]

#: Column of the rows of runs that failed: ``'<ExceptionType>: message'``.
ERROR_COLUMN = "error"
#: Start of the first line of a CSV checkpoint, before its JSON.
HEADER = "# mrac_control checkpoint "
#: Key of the fingerprint in the ``attrs`` of a Parquet checkpoint.
_ATTRS_KEY = "mrac_control_checkpoint"
#: File suffix -> the format a checkpoint of that name is written in.
SUFFIXES = {".csv": "CSV", ".parquet": "Parquet"}
#: Column of each row's checksum, see `row_digest`.
DIGEST_COLUMN = "row_digest"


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
    if path.suffix not in SUFFIXES:
        what = (f"the suffix {path.suffix!r}" if path.suffix
                else "no suffix")
        raise ValueError(f"checkpoint: {str(path)!r} has {what}, but a "
                         f"checkpoint is written as CSV ('.csv') or Parquet "
                         f"('.parquet'); name it "
                         f"{path.stem + '.csv'!r} (or .parquet)")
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


#: Texts pandas reads as a missing value (`pandas.read_csv`'s defaults).
_NA_TEXT = frozenset({"", "#N/A", "#N/A N/A", "#NA", "-1.#IND", "-1.#QNAN",
                      "-NaN", "-nan", "1.#IND", "1.#QNAN", "<NA>", "N/A", "NA",
                      "NULL", "NaN", "None", "n/a", "nan", "null"})


def _cell(value):
    """A value as the text both formats give back (for `row_digest`)."""
    if value is None or (isinstance(value, numbers.Real)
                         and not isinstance(value, (bool, np.bool_))
                         and math.isnan(value)):
        return None                # a missing cell reads back as NaN
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    text = str(value)              # what CSV writes (a tuple, an array)
    if text in _NA_TEXT:           # read back as NaN
        return None
    if text in ("True", "TRUE", "true", "False", "FALSE", "false"):
        return str(text.lower() == "true")      # read back as a bool
    try:                           # read back as a number
        number = float(text)
    except ValueError:
        return text
    return None if math.isnan(number) else repr(number)


def row_digest(row, fingerprint):
    """Return the checksum of a row of a checkpoint with a fingerprint.

    16 hex digits of the SHA-256 of the fingerprint's JSON and the
    row's cells (but `DIGEST_COLUMN`) as text, sorted by column; a
    missing cell and None count alike, a number as its float's repr, so
    that the checksum of a row read back from CSV or Parquet is the
    checksum of the row written.
    """
    cells = {key: _cell(value) for key, value in row.items()
             if key != DIGEST_COLUMN}
    text = json.dumps([fingerprint, sorted(
        (key, cell) for key, cell in cells.items() if cell is not None)],
        sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _check_digests(path, rows, fingerprint):
    """Refuse rows whose checksum does not match; drop the column."""
    for row in rows:
        stored = row.pop(DIGEST_COLUMN, None)
        if not isinstance(stored, str) or stored != row_digest(row,
                                                               fingerprint):
            what = ("has no checksum" if not isinstance(stored, str)
                    else "does not match its checksum")
            raise ValueError(
                f"checkpoint: {str(path)!r}: the row of run {row['run']} "
                f"{what} ({DIGEST_COLUMN}): its values were edited, or "
                f"copied from another file, after the run wrote them; a "
                f"checkpoint's rows are results, so it is not used: delete "
                f"the row (it is run again) or the file")
    return rows


def rows_of(path, frame, fingerprint=None):
    """The rows of a checkpoint's frame, checked against their checksums.

    `fingerprint` is the file's (None: `read_frame`'s, for the checksum).
    """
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
    if fingerprint is None:
        fingerprint = read_frame(path)[0]
    rows = _check_digests(path, rows, fingerprint)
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
    return rows_of(path, *reversed(read_frame(path)))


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
    frame = pd.DataFrame.from_records(
        [{**row, DIGEST_COLUMN: row_digest(row, fingerprint)}
         for row in rows])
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
