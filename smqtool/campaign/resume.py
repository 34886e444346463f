"""What an interrupted campaign leaves in its folder: the finished rows of ``results.csv``, nothing derived from them.

A rerun of the same command keeps those rows (:func:`smqtool.campaign.run_campaign` resumes by the
``key`` column) and simulates the others; ``summary.json``, ``report.html`` and ``worst/`` describe the
whole table, so an interruption removes them (:func:`discard_derived`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from smqtool.errors import SmqError
from smqtool.io.sweep_table import read_table

__all__ = ["DERIVED", "Interrupted", "discard_derived", "interrupted"]

#: Outputs derived from the whole table, written once every row is done (removed when a campaign is interrupted).
DERIVED = ("summary.json", "report.html", "worst")


@dataclass(frozen=True)
class Interrupted:
    """The state of a campaign's folder after an interruption.

    Attributes
    ----------
    kept : int
        Runs of this campaign (index below ``total``) with a row in ``table``; 0 without a readable table.
    total : int
        The campaign's number of runs.
    removed : tuple of str
        The derived outputs that were there and were removed (a folder ends with ``/``).
    table : Path
        ``results.csv``.
    """

    kept: int
    total: int
    removed: tuple[str, ...]
    table: Path


def discard_derived(out: Path) -> list[str]:
    """Remove the outputs derived from the whole table (:data:`DERIVED`) from ``out``; returns those that were there.

    An interrupted campaign leaves ``results.csv`` only, so that no summary describes another table.
    """
    gone = []
    for name in DERIVED:
        p = out / name
        if p.is_dir():
            for f in p.glob("run-*.yaml"):
                f.unlink(missing_ok=True)
            try:
                p.rmdir()
            except OSError:
                pass  # other files in worst/: leave the folder
            gone.append(name + "/")
        elif p.exists():
            p.unlink(missing_ok=True)
            gone.append(name)
    return gone


def interrupted(out: Path, total: int) -> Interrupted:
    """Remove the derived outputs from ``out`` and count the rows a rerun keeps (of runs 0 to ``total`` - 1)."""
    gone = discard_derived(out)
    path = out / "results.csv"
    try:
        rows = read_table(path)[1] if path.exists() else []
    except SmqError:
        rows = []
    kept = len({r[0] for r in rows if r[0].isdigit() and int(r[0]) < total})
    return Interrupted(kept, total, tuple(gone), path)
