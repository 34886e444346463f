"""``results.csv`` of a campaign: one row per run, cells as text, resumable.

Columns: ``run``, ``seed``, ``key`` (the campaign's fingerprint: a rerun keeps the rows whose key
matches), the drawn parameters (:func:`~smqtool.campaign.draws.parameter_names`), ``status``,
``outcome``, ``success``, ``reason``, ``stopped_at_s``, then every metric of the run's
``metrics.json`` by dotted key (lists by index: ``peak_thrust_use.0``), except its inputs
(``settings``) and where they came from (``provenance``), the names it repeats in every row (design,
task, scenario, plant, controller, attitude kind) and the timing figures (``wall_time_s``,
``real_time_factor``, ``compile_time_s``), which differ between two runs of the same seed and would
make the table depend on the machine.

Numbers are written with ``repr`` (they read back to the same float), None as an empty cell,
yes/no as ``true``/``false``. The metric columns are those of the first run that finishes (they
depend only on the design and the plant); a later run's metric that the header lacks is not kept.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from smqtool.errors import ArgumentError
from smqtool.io.sweep_table import read_table

__all__ = ["FIXED", "METRICS_LEFT_OUT", "cell", "flat_metrics", "parse_cell", "read_rows"]

#: Columns before the drawn parameters, and between them and the metrics.
FIXED = ("run", "seed", "key")
STATUS_COLUMNS = ("status", "outcome", "success", "reason", "stopped_at_s")
#: Keys of ``metrics.json`` that are not columns (module docstring).
METRICS_LEFT_OUT = (
    "design", "task", "scenario", "plant", "controller", "attitude_kind", "wall_time_s", "real_time_factor",
    "compile_time_s", "provenance", "status", "outcome", "reason", "stopped_at_s",
)  # fmt: skip


def flat_metrics(doc: Mapping[str, Any]) -> dict[str, Any]:
    """The metric columns of a run: its ``metrics.json`` document flattened, minus :data:`METRICS_LEFT_OUT`."""
    from smqtool.registry import flatten

    out = {}
    for k, v in flatten({k: v for k, v in doc.items() if k != "settings" and k not in METRICS_LEFT_OUT}).items():
        out[k] = v
    return out


def cell(value: Any) -> str:
    """The text of a cell (module docstring); a non-finite float is written as an empty cell."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return repr(float(value)) if math.isfinite(value) else ""
    return str(value)


def parse_cell(text: str) -> Any:
    """A cell back as a value: None, bool, int, float or the text."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_rows(
    path: Path, header: list[str] | None, key: str, runs: int
) -> tuple[list[str] | None, dict[int, list[str]]]:
    """The rows of an earlier run of the same campaign in ``path`` (by run index), and its header.

    Parameters
    ----------
    path : Path
        ``results.csv`` (may not exist).
    header : list of str or None
        The expected leading columns (fixed columns and parameters): another table is refused.
    key : str
        The campaign's fingerprint: rows with another key are not kept.
    runs : int
        Rows of runs >= ``runs`` are not kept.

    Raises
    ------
    ArgumentError
        (``--out``) the folder holds the table of another campaign (other columns).
    """
    if not path.exists():
        return None, {}
    head, rows = read_table(path)
    if header is not None and head[: len(header)] != header:
        raise ArgumentError(
            "--out", f"{path} holds results with other columns (another campaign?); use a new --out folder"
        )
    kept: dict[int, list[str]] = {}
    for r in rows:
        try:
            k = int(r[0])
        except ValueError:
            continue
        if 0 <= k < runs and r[2] == key:
            kept[k] = r
    return head, kept
