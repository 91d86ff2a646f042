"""The package's one CSV reader and one CSV writer.

Every CSV frictionlab reads (a force profile, a motion, a rig's ``t,x,u``, a stage's record, gzip-
compressed or not) goes through :func:`read_csv_columns`, so every malformed file gets the same error:
the file, the row (1 = the first data row) and the column. Every CSV it writes goes through
:func:`write_csv`, in one of two number formats, each file keeping the one it has always had:
``"full"`` (``%.17g``: the command line's outputs, ``simulate``/``predict``/``rig``) and ``"shortest"``
(Python's shortest round-trip ``repr``, integers as integers, text as text: the reproductions' figures'
data, the studies' results). The studies' rows stream through :class:`RowWriter` (append one chunk of
rows at a time, so an interrupted study keeps what it finished) in the ``"shortest"`` format, and come
back through :func:`read_rows`.
"""
from __future__ import annotations

import csv
import gzip
import math
from pathlib import Path
from typing import Dict, Iterable, Sequence

import numpy as np

from .._errors import InputError

__all__ = ["read_csv_columns", "read_header", "write_csv", "NUMBER_FORMATS", "RowWriter", "read_rows"]

#: The writer's number formats (see the module docs).
NUMBER_FORMATS = ("full", "shortest")


def _open_text(path: Path):
    opener = gzip.open if path.name.endswith(".gz") else open
    try:
        return opener(path, "rt", newline="")
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror or e}") from None


def read_header(path) -> list:
    """A CSV's column names (its first line; ``.gz``: gzip-compressed), without reading the rest."""
    path = Path(path)
    fh = _open_text(path)
    try:
        with fh:
            return [h.strip() for h in fh.readline().split(",")]
    except (OSError, EOFError, UnicodeDecodeError) as e:
        raise InputError(f"invalid data file {str(path)!r}: {e}") from None


def read_csv_columns(path, required: Sequence[str], *, optional: Sequence[str] = (),
                     allow_extra: bool = False) -> Dict[str, np.ndarray]:
    """Read a numeric CSV with a header (``.gz``: gzip-compressed): the ``required`` columns, and those
    of ``optional`` the file has; every cell read must be a finite number. Other columns are an error
    unless ``allow_extra`` (then they are not read at all).

    Errors name the file, the row (1 = the first data row) and the column.
    """
    path = Path(path)
    fh = _open_text(path)
    try:
        with fh:
            return _read(path, csv.reader(fh), list(required), list(optional), allow_extra)
    except (OSError, EOFError, UnicodeDecodeError) as e:
        raise InputError(f"invalid data file {str(path)!r}: {e}") from None


def _read(path: Path, reader: Iterable, required, optional, allow_extra) -> Dict[str, np.ndarray]:
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        raise InputError(f"invalid {path}: the file is empty (expected the header {','.join(required)})") from None
    missing = [c for c in required if c not in header]
    if missing:
        raise InputError(f"invalid {path}: missing column {missing[0]!r} (header is {','.join(header)!r}, "
                         f"expected {','.join(required)!r})")
    known = required + optional
    extra = [c for c in header if c not in known]
    if extra and not allow_extra:
        raise InputError(f"invalid {path}: unexpected column {extra[0]!r} (expected exactly {','.join(required)!r})")
    if len(set(header)) != len(header):
        raise InputError(f"invalid {path}: a column name appears twice in {','.join(header)!r}")
    idx = {c: header.index(c) for c in known if c in header}
    cols: Dict[str, list] = {c: [] for c in idx}
    for r, row in enumerate(reader, start=1):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise InputError(f"invalid {path}: row {r} has {len(row)} cells, the header has {len(header)}")
        for c, i in idx.items():
            cell = row[i].strip()
            try:
                v = float(cell)
            except ValueError:
                raise InputError(f"invalid {path}: row {r}, column {c!r}: {cell!r} is not a number") from None
            if not math.isfinite(v):
                raise InputError(f"invalid {path}: row {r}, column {c!r}: {cell!r} is not a finite number")
            cols[c].append(v)
    return {c: np.asarray(v, dtype=float) for c, v in cols.items()}


def write_csv(path, columns: Dict[str, np.ndarray], *, numbers: str = "full", nan_as_empty: bool = False) -> Path:
    """Write equally long named columns under a header, the folder made if missing. ``numbers``:
    ``"full"``, every value as a float to ``%.17g``; ``"shortest"``, a float in its shortest round-trip
    form, an integer as such, anything else as text. ``nan_as_empty``: a NaN is an empty cell (a value
    that does not exist, as ``predict``'s rows before the protocol's warm-up)."""
    if numbers not in NUMBER_FORMATS:
        raise InputError(f"invalid numbers = {numbers!r}: expected one of {', '.join(NUMBER_FORMATS)}")
    path = Path(path)
    names = list(columns)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        if numbers == "full" and nan_as_empty:
            data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
            with path.open("w", newline="") as fh:
                fh.write(",".join(names) + "\n")
                for row in data:
                    fh.write(",".join("" if v != v else "%.17g" % v for v in row) + "\n")
        elif numbers == "full":
            data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
            np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
        else:
            data = [np.asarray(columns[n]) for n in names]
            with path.open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(names)
                for row in zip(*data):
                    w.writerow([_cell(v) for v in row])
    except OSError as e:
        raise InputError(f"cannot write {path}: {e.strerror}") from None
    return path


def _cell(v):
    """A CSV cell: a float in shortest round-trip form, an integer as such, None as an empty cell,
    anything else as text."""
    if v is None:
        return ""
    if np.issubdtype(type(v), np.floating):
        return repr(float(v))
    if np.issubdtype(type(v), np.integer) or isinstance(v, (bool, np.bool_)):
        return int(v)
    return str(v)


class RowWriter:
    """Rows of named cells appended to a CSV (``"shortest"`` numbers), the header written when the file
    is new; each :meth:`write` is flushed, so what was written survives an interruption."""

    def __init__(self, path, columns: Sequence[str]):
        self.path = Path(path)
        self.columns = list(columns)
        new = not self.path.exists()
        try:
            self._fh = self.path.open("a", newline="")
        except OSError as e:
            raise InputError(f"cannot write {self.path}: {e.strerror}") from None
        self._w = csv.writer(self._fh)
        if new:
            self._w.writerow(self.columns)

    def write(self, rows: Iterable[dict]) -> None:
        for r in rows:
            self._w.writerow([_cell(r.get(c)) for c in self.columns])
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def read_rows(path) -> list:
    """The rows of a CSV as dicts of text cells (what :class:`RowWriter` wrote), [] if there is no file."""
    path = Path(path)
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))
