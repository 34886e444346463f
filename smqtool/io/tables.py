"""CSV (and JSON) tables: the only module that formats or parses CSV text.

Readers return plain rows or arrays and raise the error class they are given
(:class:`~smqtool.errors.DesignError` or a subclass) naming the file, the line
and the column; what the columns *mean* is checked by the layer that uses
them (:mod:`smqtool.trajectory.tasks.sampled`, :mod:`smqtool.trajectory.tasks.profile`,
:mod:`smqtool.wrenchset.wrench_file`). Writers return text; the caller writes
it atomically (:mod:`smqtool._atomic`), or appends it a whole line at a time
(the sweep tables of :mod:`smqtool.io.sweep_table`, which build their lines
with :func:`csv_line` and parse them back with :func:`parse_csv_text`).
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import DesignError, TaskError
from smqtool.io.schema import MAX_MAGNITUDE

FloatArray = NDArray[np.float64]

__all__ = [
    "MAX_CSV_BYTES",
    "columns_csv_text",
    "csv_line",
    "json_table_text",
    "matrix_csv_text",
    "parse_csv_text",
    "read_csv_rows",
    "read_number_rows",
    "rows_csv_text",
]


#: Largest CSV input file [bytes].
MAX_CSV_BYTES = 64_000_000


def _read_text(path: Path, error: type[DesignError], what: str, detail: bool = True) -> str:
    try:
        size = path.stat().st_size
        if size > MAX_CSV_BYTES:
            raise error(str(path), "", f"{what} is {size:,} bytes, at most {MAX_CSV_BYTES:,} allowed")
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        why = f"{exc.__class__.__name__}: {exc}" if detail else exc.__class__.__name__
        raise error(str(path), "", f"cannot read {what} ({why})") from None


def read_csv_rows(path: Path, error: type[DesignError], what: str = "CSV file") -> list[tuple[int, list[str]]]:
    """The rows of a CSV file as ``(line number, fields)``; empty rows and ``#`` comment rows left out.

    Parameters
    ----------
    path : Path
    error : type of DesignError
        Raised (with the file name) when the file cannot be read.
    what : str
        How the file is named in that message, e.g. ``"profile CSV"``.
    """
    text = _read_text(path, error, what)
    return [(k + 1, r) for k, r in enumerate(csv.reader(text.splitlines())) if r and not r[0].lstrip().startswith("#")]


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def read_number_rows(path: Path, columns: Sequence[str], example: str) -> FloatArray:
    """A headerless-or-headed CSV of exactly ``len(columns)`` finite numbers a row.

    Blank lines and lines starting with ``#`` are skipped; the first remaining
    row may be a header (then none of its fields may be a number).

    Returns
    -------
    ndarray, shape (m, len(columns))

    Raises
    ------
    TaskError
        Unreadable file, wrong column count, non-numeric or non-finite value,
        or no data rows (``example`` says what rows were expected).
    """
    src = str(path)
    text = _read_text(path, TaskError, "file", detail=False)
    rows: list[list[float]] = []
    header_allowed = True
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = [f.strip() for f in line.split(",")]
        values = [_number(f) for f in fields]
        if header_allowed and all(v is None for v in values):
            header_allowed = False
            continue
        header_allowed = False
        if len(fields) != len(columns):
            raise TaskError(
                src, f"line {lineno}", f"expected {len(columns)} columns ({', '.join(columns)}), found {len(fields)}"
            )
        for col, (f, v) in enumerate(zip(fields, values, strict=True)):
            if v is None:
                raise TaskError(src, f"line {lineno}, column {columns[col]}", f"not a number: {f!r}")
            if not np.isfinite(v):
                raise TaskError(src, f"line {lineno}, column {columns[col]}", f"not finite: {f!r}")
            if abs(v) > MAX_MAGNITUDE:
                where = f"line {lineno}, column {columns[col]}"
                raise TaskError(src, where, f"must be within [-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}], got {v:g}")
        rows.append([float(v) for v in values if v is not None])
    if not rows:
        raise TaskError(src, "", f"no {example}")
    return np.asarray(rows, dtype=float)


def columns_csv_text(names: Sequence[str], columns: Sequence[FloatArray], comment: str = "") -> str:
    """CSV text of equal-length columns at full precision (``%.17g``), ``comment`` lines first (``# ``).

    Parameters
    ----------
    names : sequence of str
        Header fields.
    columns : sequence of ndarray, each shape (m,)
    comment : str
        Lines put first, each prefixed with ``# ``.
    """
    lines = [f"# {ln}" for ln in comment.splitlines()] + [",".join(names)]
    lines += [",".join(f"{v:.17g}" for v in row) for row in zip(*columns, strict=True)]
    return "\n".join(lines) + "\n"


def matrix_csv_text(header: str, rows: FloatArray, fmt: str = "%.12g") -> str:
    """CSV text of a 2-D array under one header line.

    Parameters
    ----------
    header : str
        The header line, e.g. ``"x1,x2,x3"``.
    rows : ndarray, shape (m, k)
    fmt : str
        printf-style format of every cell (default ``%.12g``).
    """
    buf = io.StringIO()
    np.savetxt(buf, rows, delimiter=",", header=header, comments="", fmt=fmt)
    return buf.getvalue()


def csv_line(cells: Sequence[str], end: str = "\n") -> str:
    """One CSV row (the csv module's default quoting) of already formatted cells, ended by ``end``.

    Parameters
    ----------
    cells : sequence of str
        An empty string is an empty cell.
    end : str
        The line terminator (``"\n"``; the csv module's own default is ``"\r\n"``).
    """
    buf = io.StringIO(newline="")
    csv.writer(buf, lineterminator=end).writerow(list(cells))
    return buf.getvalue()


def rows_csv_text(header: Sequence[str], rows: Iterable[Sequence[str]], end: str = "\r\n") -> str:
    """CSV text of a header and rows of already formatted cells (:func:`csv_line` each).

    Parameters
    ----------
    header : sequence of str
    rows : iterable of sequences of str
        One sequence per row; an empty string is an empty cell.
    end : str
        The line terminator (default ``"\r\n"``, the csv module's default dialect).
    """
    return csv_line(header, end) + "".join(csv_line(row, end) for row in rows)


def parse_csv_text(text: str) -> list[list[str]]:
    """The rows of CSV text as lists of cell strings (quoting undone; no row skipped)."""
    return list(csv.reader(io.StringIO(text)))


def json_table_text(doc: Any) -> str:
    """JSON text of a table document (one-space indent, trailing newline)."""
    return json.dumps(doc, indent=1) + "\n"
