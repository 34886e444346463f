"""The document of ``feasible-set compute --json`` (stable keys, README "feasible-set")."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets
    from smqtool.wrenchset.queries import FeasibleSetSummary

__all__ = ["feasible_set_document"]


def feasible_set_document(
    platform: Platform,
    sets: FeasibleSets,
    report: FeasibleSetSummary,
    source: str,
    refine: int,
    files: Sequence[str] | None = None,
) -> dict[str, Any]:
    """The summary of a design's feasible sets: where G is, the hover margin, each set's measures and bounds.

    Parameters
    ----------
    platform : Platform
    sets : FeasibleSets
        The sets computed (:func:`smqtool.wrenchset.polytopes.force_moment_sets.feasible_sets`).
    report : FeasibleSetSummary
        Where G lies and its margins (:func:`smqtool.wrenchset.queries.summarise`).
    source : str
        The design file.
    refine : int
        The refinement rounds asked for.
    files : sequence of str, optional
        The meshes and tables written (``--out``): the key ``files`` when given.
    """
    from smqtool.wrenchset.polytopes.export import set_to_dict

    out: dict[str, Any] = {
        "design": platform.name,
        "source": source,
        "slice": sets.slice,
        "method": sets.method,
        "directions": sets.force.directions,
        "refine": refine,
        "G": (sets.G + 0.0).tolist(),
        "G_feasible": report.G_feasible,
        "G_in_interior": report.G_in_interior,
        "full_dimensional": report.full_dimensional,
        "hover_margin_N": report.hover_margin.value,
        "hover_margin_lower_bound_N": report.hover_margin.lower if report.hover_margin.lower > float("-inf") else None,
        "characteristic_length_m": report.hover_margin.length,
        "sets": {},
    }
    for block in ("force", "moment"):
        d = set_to_dict(sets.set(block), with_polytopes=False)
        bm = report.block_margin(block)
        d["G_point"] = (sets.G_block(block) + 0.0).tolist()
        d["G_margin"] = {"lower": bm.lower, "upper": bm.upper}
        out["sets"][block] = d
    if files is not None:
        out["files"] = list(files)
    return out
