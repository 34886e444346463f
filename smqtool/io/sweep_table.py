"""Row tables on disk, cells as text: a design sweep's ``results.csv``, ``pareto.csv``, ``history.csv``, a campaign's
``results.csv``.

Rows are appended one ``write`` each (a whole line on an ``O_APPEND`` file), so
an interrupted sweep leaves only complete rows; a torn last line (no newline)
is ignored when the table is read back. Whole tables are written atomically.
The CSV text itself (``\\n``-terminated lines, the csv module's quoting) is
made and parsed by :mod:`smqtool.io.tables`.
"""

from __future__ import annotations

import os
from pathlib import Path

from smqtool._atomic import write_text_atomic
from smqtool.errors import DesignError
from smqtool.io.tables import csv_line, parse_csv_text, rows_csv_text

__all__ = ["append_row", "read_table", "write_table"]


def write_table(path: str | Path, header: list[str], rows: list[list[str]]) -> Path:
    """Write a whole table atomically (temporary file, then rename); returns the path written."""
    return write_text_atomic(path, rows_csv_text(header, rows, end="\n"))


def append_row(path: str | Path, header: list[str], row: list[str]) -> None:
    """Append one row (writing the header first when the file is new or empty).

    Raises
    ------
    ValueError
        When ``row`` and ``header`` differ in length.
    """
    if len(row) != len(header):
        raise ValueError(f"row has {len(row)} cells, header {len(header)}")
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(p, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
    try:
        text = csv_line(row)
        if os.fstat(fd).st_size == 0:
            text = csv_line(header) + text
        os.write(fd, text.encode("utf-8"))
    finally:
        os.close(fd)


def read_table(path: str | Path) -> tuple[list[str], list[list[str]]]:
    """Header and complete rows of a table (a torn last line and rows of the wrong width are dropped).

    Raises
    ------
    DesignError
        When the file cannot be read or has no header.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise DesignError(str(p), "", f"cannot read table ({exc.__class__.__name__}: {exc})") from None
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    rows = parse_csv_text(text)
    if not rows:
        raise DesignError(str(p), "", "empty table (no header)")
    header = rows[0]
    return header, [r for r in rows[1:] if len(r) == len(header)]
