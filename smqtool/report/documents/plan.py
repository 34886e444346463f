"""The document of ``plan --json`` (keys in docs/planning.md): the plan's mapping, or why the route cannot be flown."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from smqtool.planning.result import PlanResult

__all__ = ["plan_document", "unflyable_document"]


def plan_document(result: PlanResult, plot: Path) -> dict[str, Any]:
    """:meth:`~smqtool.planning.result.PlanResult.to_dict`, with the figure written at ``plot`` in ``outputs.plot``."""
    doc = result.to_dict()
    doc["outputs"]["plot"] = str(plot)
    return doc


def unflyable_document(route: str, design: str, reason: str) -> dict[str, Any]:
    """The document when no trajectory can fly the route (status ``unflyable``, the reason)."""
    return {"route": route, "design": design, "status": "unflyable", "reason": reason}
