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

from smqtool.io.tables import read_number_rows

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


def load_wrench_csv(path: str | Path) -> WrenchSamples:
    """Read a wrench CSV file (module docstring; the table is read by :mod:`smqtool.io.tables`).

    Raises
    ------
    TaskError
        Unreadable file, wrong column count, non-numeric or non-finite value,
        or no data rows; the message is one ``FILE: line N, column C: problem`` line.
    """
    data = read_number_rows(Path(path), COLUMNS, f"wrench samples (expected rows {','.join(COLUMNS)})")
    return WrenchSamples(t=data[:, 0], U=data[:, 1:], source=str(path))
