"""Fault tolerance: what a design keeps after one (or two) of its quadrotors fail.

A failed quadrotor gives no thrust (``Lambda_j = 0``) and its mass stays on the frame at its
joint (:func:`smqtool.model.failures.with_failed`). Every failure case is the reduced design,
assessed by the one capability path (:func:`smqtool.wrenchset.assessment.assess_design`):
rank and actuation class of the remaining B (Proposition 1), hover at level attitude, hover
margin (signed: minus the distance of G to the set when it cannot hover), maximum payload and
minimum lateral force. A design is **fault tolerant** (for ``count`` failures) when it stays
fully actuated and can hover after every combination of ``count`` failures.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

from smqtool.errors import ArgumentError
from smqtool.model.failures import with_failed
from smqtool.model.platform import Platform
from smqtool.wrenchset.assessment import assess_design

__all__ = ["MAX_CASES", "FaultAnalysis", "FaultCase", "analyse_faults"]

#: Failure combinations assessed at most (C(n, count)); more is refused as unbounded work.
MAX_CASES = 2000


@dataclass(frozen=True)
class FaultCase:
    """One failure case.

    Attributes
    ----------
    failed : tuple of str
        Names of the failed quadrotors.
    rank : int
        Rank of the remaining B (7).
    actuation_class : str
        ``full SE(3)`` or the 5-DOF class with its unactuated axis.
    hover_feasible : bool
        Whether G (level attitude) is still feasible.
    hover_margin : float
        Signed hover margin of the reduced design [N] (negative: cannot hover).
    max_payload_kg : float
        Maximum payload at the CoM [kg] (negative: the mass to remove before it can hover).
    min_lateral_N : float or None
        Minimum lateral force over headings while hovering [N]; None when it cannot hover.
    lost : str
        What the failure costs, in words.
    """

    failed: tuple[str, ...]
    rank: int
    actuation_class: str
    hover_feasible: bool
    hover_margin: float
    max_payload_kg: float
    min_lateral_N: float | None
    lost: str

    def to_dict(self) -> dict[str, Any]:
        """JSON object of ``check-design --faults`` (keys in the README)."""
        return {
            "failed": list(self.failed),
            "rank": self.rank,
            "actuation_class": self.actuation_class,
            "hover_feasible": self.hover_feasible,
            "hover_margin": self.hover_margin,
            "max_payload_kg": self.max_payload_kg,
            "min_lateral_force_N": self.min_lateral_N,
            "lost": self.lost,
        }


@dataclass(frozen=True)
class FaultAnalysis:
    """Every case of ``count`` simultaneous failures, the worst case and the verdict.

    Attributes
    ----------
    count : int
        Quadrotors failed at once (1 or 2).
    cases : tuple of FaultCase
        One per combination, in design-file order.
    fault_tolerant : bool
        Fully actuated and able to hover after every case.
    reason : str
        Why (the first case that breaks it, or that none does).
    """

    count: int
    cases: tuple[FaultCase, ...]
    fault_tolerant: bool
    reason: str

    def worst(self) -> dict[str, Any]:
        """The worst case of each figure: ``{figure: {"min": value, "failed": [names]}}``.

        ``min_lateral_force_N`` is null (with its case) when some case cannot hover.
        """
        out: dict[str, Any] = {}
        for key, get in (
            ("hover_margin", lambda c: c.hover_margin),
            ("max_payload_kg", lambda c: c.max_payload_kg),
            ("min_lateral_force_N", lambda c: -math.inf if c.min_lateral_N is None else c.min_lateral_N),
            ("rank", lambda c: c.rank),
        ):
            case = min(self.cases, key=get)
            value = get(case)
            out[key] = {"min": None if value == -math.inf else value, "failed": list(case.failed)}
        return out

    def to_dict(self) -> dict[str, Any]:
        """The ``faults`` part of ``check-design --json``."""
        return {
            "count": self.count,
            "fault_tolerant": self.fault_tolerant,
            "reason": self.reason,
            "cases": [c.to_dict() for c in self.cases],
            "worst": self.worst(),
        }


def _lost(rank: int, actuation_class: str, collinear: bool, hover: bool, margin: float) -> str:
    parts = []
    if rank < 6:
        why = " (the remaining attachment points are collinear: Proposition 1)" if collinear else ""
        parts.append(f"full actuation: rank {rank}, {actuation_class}{why}")
    if not hover:
        parts.append(f"hover: G is outside the feasible set by {-margin:.4g} N")
    return "; ".join(parts) if parts else f"nothing: fully actuated, hovers with margin {margin:.4g} N"


def _case(platform: Platform, failed: tuple[int, ...]) -> FaultCase:
    reduced = with_failed(platform, failed)
    a = assess_design(reduced)
    act, cap = a.actuation, a.capability
    collinear = act.rank < 6 and act.noncollinear_triple is None
    return FaultCase(
        failed=tuple(platform.quadrotors[i].name for i in failed),
        rank=act.rank,
        actuation_class=act.actuation_class,
        hover_feasible=a.hover.feasible,
        hover_margin=cap.margin.value,
        max_payload_kg=cap.max_payload_kg,
        min_lateral_N=cap.lateral_min_N,
        lost=_lost(act.rank, act.actuation_class, collinear, a.hover.feasible, cap.margin.value),
    )


def analyse_faults(platform: Platform, count: int = 1) -> FaultAnalysis:
    """Assess every combination of ``count`` failed quadrotors (module docstring).

    Parameters
    ----------
    platform : Platform
    count : int
        1 (every single failure) or 2 (every pair); fewer than the number of quadrotors.

    Returns
    -------
    FaultAnalysis

    Raises
    ------
    ArgumentError
        ``count`` not 1 or 2, not below n, or more than :data:`MAX_CASES` combinations.
    """
    n = platform.n
    if count not in (1, 2):
        raise ArgumentError("faults", f"must be 1 or 2 (quadrotors failed at once), not {count}")
    if count >= n:
        raise ArgumentError("faults", f"{count} failures leave no quadrotor of the {n} of {platform.name}")
    if math.comb(n, count) > MAX_CASES:
        raise ArgumentError("faults", f"{math.comb(n, count)} failure cases exceed the budget of {MAX_CASES}")
    cases = tuple(_case(platform, f) for f in itertools.combinations(range(n), count))
    broken = [c for c in cases if c.rank < 6 or not c.hover_feasible]
    if broken:
        reason = f"after losing {', '.join(broken[0].failed)} it loses {broken[0].lost}"
        if len(broken) > 1:
            reason += f" ({len(broken)} of {len(cases)} cases lose something)"
    else:
        worst = min(cases, key=lambda c: c.hover_margin)
        reason = (
            f"fully actuated and hovers after every case; smallest hover margin {worst.hover_margin:.4g} N "
            f"(without {', '.join(worst.failed)})"
        )
    return FaultAnalysis(count, cases, not broken, reason)
