"""Provenance of a report: which smqtool, which command, when, and which input files (with a content hash).

The record goes into ``metrics.json`` (key ``provenance``) and into the HTML
report, so that a result can be traced to the exact design, task and scenario
files it was computed from: a file edited afterwards has a different SHA-256.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import shlex
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smqtool import __version__

__all__ = ["Provenance", "SourceFile", "collect_provenance", "command_line"]


@dataclass(frozen=True)
class SourceFile:
    """One input file.

    Attributes
    ----------
    role : str
        ``"design"``, ``"task"``, ``"scenario"``, ``"gains"``...
    path : str
        The file's absolute path when the report was made.
    sha256 : str
        Hex SHA-256 of the file's bytes.
    """

    role: str
    path: str
    sha256: str


@dataclass(frozen=True)
class Provenance:
    """Where a report comes from.

    Attributes
    ----------
    version : str
        smqtool's version.
    command_line : str
        The command as typed (``smqtool`` and its arguments, shell-quoted).
    timestamp_utc : str
        ISO 8601 time the record was made, UTC, to the second (``2026-12-16T21:05:00Z``).
    files : tuple of SourceFile
    """

    version: str
    command_line: str
    timestamp_utc: str
    files: tuple[SourceFile, ...]

    def to_dict(self) -> dict[str, Any]:
        """The JSON document (``metrics.json`` key ``provenance``)."""
        return {
            "smqtool_version": self.version,
            "command_line": self.command_line,
            "timestamp_utc": self.timestamp_utc,
            "files": {f.role: {"path": f.path, "sha256": f.sha256} for f in self.files},
        }


def command_line(argv: Sequence[str] | None = None) -> str:
    """``smqtool`` followed by the arguments of ``argv`` (default ``sys.argv``), shell-quoted."""
    args = list(sys.argv if argv is None else argv)
    return shlex.join(["smqtool", *args[1:]])


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 16), b""):
            h.update(chunk)
    return h.hexdigest()


def collect_provenance(
    files: Mapping[str, object],
    argv: Sequence[str] | None = None,
    now: _dt.datetime | None = None,
) -> Provenance:
    """The provenance record of a report made now from ``files``.

    Parameters
    ----------
    files : mapping of role to path or None
        Input files by role; None or empty entries (no scenario file: the ideal
        default) are left out.
    argv : sequence of str, optional
        The command's ``sys.argv`` (default: the running process's).
    now : datetime, optional
        The time to record (default: the current UTC time).

    Returns
    -------
    Provenance
    """
    stamp = (now or _dt.datetime.now(_dt.UTC)).astimezone(_dt.UTC).replace(microsecond=0)
    found = []
    for role, p in files.items():
        if p is None or str(p) == "":
            continue
        path = Path(str(p)).resolve()
        found.append(SourceFile(role, str(path), _sha256(path)))
    return Provenance(__version__, command_line(argv), stamp.isoformat().replace("+00:00", "Z"), tuple(found))
