"""The document of ``allocate --json`` (stable keys, README "allocate")."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from smqtool.allocation.result import AllocationResult
    from smqtool.model.platform import Platform

__all__ = ["allocation_document"]


def allocation_document(platform: Platform, requested_solver: str, res: AllocationResult) -> dict[str, Any]:
    """The design's name, the solver asked for, then the allocation (:meth:`AllocationResult.to_dict`).

    Parameters
    ----------
    platform : Platform
        The design allocated for (its quadrotors name the per-quadrotor entries).
    requested_solver : str
        The ``--solver`` given (``auto`` included); the one used is the allocation's ``solver``.
    res : AllocationResult
    """
    names = [q.name for q in platform.quadrotors]
    return {"design": platform.name, "requested_solver": requested_solver, **res.to_dict(names)}
