"""Rows of a sweep's results table: columns, cell text, parsing back, constraint verdicts.

Columns: ``candidate, key, status, reason``, the parameters, the metrics,
one ``meets: <constraint>`` column per constraint, and ``feasible`` (status
``ok`` and every constraint met). Cells are text: numbers in ``repr`` form
(round-trip exact), ``true``/``false``, and an empty cell for a metric that
was not computed or is not defined.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass

from smqtool.studio.evaluate import CandidateResult, CandidateStatus
from smqtool.studio.spec import SweepSpec

__all__ = ["SweepRow", "candidate_key", "header", "parse_cell", "result_cells", "row_from_cells"]

Value = float | bool | None
FIXED = ("candidate", "key", "status", "reason")


def header(spec: SweepSpec) -> list[str]:
    """The results table's column names."""
    return (
        list(FIXED)
        + spec.parameter_names()
        + list(spec.metrics)
        + [f"meets: {c.text}" for c in spec.constraints]
        + ["feasible"]
    )


def cell(x: Value, integer: bool = False) -> str:
    """Text of one value (see module docstring)."""
    if x is None:
        return ""
    if isinstance(x, bool):
        return "true" if x else "false"
    if integer or isinstance(x, int):
        return str(int(x))
    return repr(float(x))


def parse_cell(text: str) -> Value:
    """Inverse of :func:`cell` (integers come back as float)."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    return float(text)


def candidate_key(spec: SweepSpec, fingerprint: str, params: dict[str, float]) -> str:
    """Identity of a candidate's row: its parameter values plus everything else that decides the row."""
    cells = [cell(params[p.name], p.integer) for p in spec.parameters]
    return hashlib.sha256(json.dumps([fingerprint, cells]).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class SweepRow:
    """One row: the cells as written plus the parsed values."""

    index: int
    cells: tuple[str, ...]
    status: str
    reason: str
    params: dict[str, float]
    metrics: dict[str, Value]
    verdicts: tuple[bool, ...]
    feasible: bool


def result_cells(spec: SweepSpec, key: str, params: dict[str, float], res: CandidateResult) -> list[str]:
    """The cells of a freshly evaluated candidate."""
    verdicts = [c.holds(res.metrics.get(c.metric)) for c in spec.constraints]
    ok = res.status is CandidateStatus.OK
    return (
        [str(res.index), key, res.status.value, res.reason]
        + [cell(params[p.name], p.integer) for p in spec.parameters]
        + [cell(res.metrics.get(m)) for m in spec.metrics]
        + [cell(ok and v) for v in verdicts]
        + [cell(ok and all(verdicts))]
    )


def row_from_cells(spec: SweepSpec, cells: list[str]) -> SweepRow:
    """Parse a row of the results table (its column order is :func:`header`)."""
    names = header(spec)
    d = dict(zip(names, cells, strict=True))
    params = {p.name: float(d[p.name]) for p in spec.parameters}
    metrics = {m: parse_cell(d[m]) for m in spec.metrics}
    verdicts = tuple(d[f"meets: {c.text}"] == "true" for c in spec.constraints)
    return SweepRow(
        index=int(d["candidate"]),
        cells=tuple(cells),
        status=d["status"],
        reason=d["reason"],
        params=params,
        metrics=metrics,
        verdicts=verdicts,
        feasible=d["feasible"] == "true",
    )


def objective_vector(spec: SweepSpec, row: SweepRow) -> list[float] | None:
    """Objective values as minimisation (maximised ones negated); None if one is missing or NaN."""
    out = []
    for o in spec.objectives:
        v = row.metrics.get(o.metric)
        if v is None or math.isnan(float(v)):
            return None
        out.append(o.sign * float(v))
    return out
