"""The document of ``compare --json`` (and of ``compare.json`` in its ``--out`` folder; README "compare")."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from smqtool.report.serialize import num

if TYPE_CHECKING:
    from smqtool.studio.outputs import Comparison

__all__ = ["compare_document"]


def _json_value(v: float | bool | None) -> float | bool | str | None:
    return v if v is None or isinstance(v, bool | int) else num(v)


def compare_document(cmp: Comparison, outputs: Mapping[str, str] | None = None) -> dict[str, Any]:
    """Designs, their files, the tasks and one entry per row (values, notes, the best designs).

    Parameters
    ----------
    cmp : Comparison
        :func:`smqtool.studio.outputs.build_comparison`.
    outputs : Mapping of str to str, optional
        The files written (``compare --out``), by role: the key ``outputs`` when given (``compare --json``
        always gives it; ``compare.json`` has none).
    """
    from smqtool.studio.outputs import best_index

    rows = []
    for row in cmp.rows:
        rows.append(
            {
                "key": row.key,
                "label": row.label,
                "better": row.better,
                "values": {d: _json_value(v) for d, v in zip(cmp.designs, row.values, strict=True)},
                "notes": {d: n for d, n in zip(cmp.designs, row.notes, strict=True) if n},
                "best": [cmp.designs[i] for i in best_index(row)],
            }
        )
    doc: dict[str, Any] = {
        "designs": list(cmp.designs),
        "sources": dict(zip(cmp.designs, cmp.sources, strict=True)),
        "tasks": list(cmp.tasks),
        "rows": rows,
    }
    if outputs is not None:
        doc["outputs"] = dict(outputs)
    return doc
