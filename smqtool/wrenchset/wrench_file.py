"""Read a wrench trajectory from CSV: rows ``t, u_f1, u_f2, u_f3, u_tau1, u_tau2, u_tau3``.

Format: comma-separated, seven numbers a row -- time [s], control force u_f
[N] and moment u_tau [N m], both in F_O at the system CoM (NED). Blank lines
and lines starting with ``#`` are skipped; the first remaining row may be a
header (then none of its fields may be a number). Anything else that is not
a finite number is an error naming the file, the line and the column.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import TaskError

FloatArray = NDArray[np.float64]

__all__ = ["COLUMNS", "WrenchSamples", "load_wrench_csv"]

COLUMNS = ("t", "u_f1", "u_f2", "u_f3", "u_tau1", "u_tau2", "u_tau3")


@dataclass(frozen=True)
class WrenchSamples:
    """A sampled wrench trajectory.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Sample times [s].
    U : ndarray, shape (m, 6)
        Wrenches ``[u_f; u_tau]``, F_O at x_c [N, N m].
    source : str
        File it was read from.
    """

    t: FloatArray
    U: FloatArray
    source: str


def _number(text: str) -> float | None:
    try:
        v = float(text)
    except ValueError:
        return None
    return v


def load_wrench_csv(path: str | Path) -> WrenchSamples:
    """Read a wrench CSV file (module docstring).

    Raises
    ------
    TaskError
        Unreadable file, wrong column count, non-numeric or non-finite value,
        or no data rows; the message is one ``FILE: line N, column C: problem`` line.
    """
    src = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise TaskError(src, "", f"cannot read file ({exc.__class__.__name__})") from None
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
        if len(fields) != len(COLUMNS):
            raise TaskError(
                src, f"line {lineno}", f"expected {len(COLUMNS)} columns ({', '.join(COLUMNS)}), found {len(fields)}"
            )
        for col, (f, v) in enumerate(zip(fields, values, strict=True)):
            if v is None:
                raise TaskError(src, f"line {lineno}, column {COLUMNS[col]}", f"not a number: {f!r}")
            if not np.isfinite(v):
                raise TaskError(src, f"line {lineno}, column {COLUMNS[col]}", f"not finite: {f!r}")
        rows.append([float(v) for v in values if v is not None])
    if not rows:
        raise TaskError(src, "", "no wrench samples (expected rows t,u_f1,u_f2,u_f3,u_tau1,u_tau2,u_tau3)")
    data = np.asarray(rows, dtype=float)
    return WrenchSamples(t=data[:, 0], U=data[:, 1:], source=src)
