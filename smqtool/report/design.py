"""The ``check-design`` report: mass properties, B(d), hover, capability (Sections II, III-A).

:func:`check_design` assembles a :class:`DesignReport`; :meth:`DesignReport.to_dict`
gives the stable JSON document of ``smqtool check-design --json`` (keys in the README).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from smqtool.allocation.result import AllocationResult
from smqtool.allocation.socp import SocpAllocator
from smqtool.design.loader import Design, ReferenceFigure
from smqtool.model.actuation import RANK_RTOL, ActuationAnalysis, analyse_actuation
from smqtool.wrenchset.capability import Capability, capability

__all__ = ["DesignReport", "check_design", "REQUIREMENTS"]

#: Requirements :meth:`DesignReport.failed_requirements` understands.
REQUIREMENTS = ("full-actuation", "hover")


@dataclass(frozen=True)
class DesignReport:
    """Everything ``check-design`` reports about one design.

    Attributes
    ----------
    design : Design
    actuation : ActuationAnalysis
    hover : AllocationResult
        Minimum-norm allocation (9)-(12) of G at level attitude (SOCP).
    capability : Capability
    """

    design: Design
    actuation: ActuationAnalysis
    hover: AllocationResult
    capability: Capability

    def figures(self) -> dict[str, float | None]:
        """Flat figure table, keyed like :data:`smqtool.design.loader.REFERENCE_FIGURES`."""
        c = self.capability
        return {
            "mass_kg": self.design.platform.mbar,
            "max_payload_kg": c.max_payload_kg,
            "max_lateral_force_N.north": c.lateral_north_N,
            "max_lateral_force_N.east": c.lateral_east_N,
            "max_lateral_force_N.min_over_directions": c.lateral_min_N,
            "max_horizontal_force_N": c.horizontal_N,
            "max_torque_Nm.roll": c.torque("roll"),
            "max_torque_Nm.pitch": c.torque("pitch"),
            "max_torque_Nm.yaw": c.torque("yaw"),
            "hover_margin": c.margin.radius,
        }

    def failed_requirements(self, required: list[str]) -> list[str]:
        """The subset of ``required`` (names in :data:`REQUIREMENTS`) this design fails."""
        failed = []
        for req in required:
            if req == "full-actuation" and not self.actuation.fully_actuated:
                failed.append(req)
            if req == "hover" and not self.hover.feasible:
                failed.append(req)
        return failed

    def reference_rows(self) -> list[tuple[ReferenceFigure, float | None]]:
        """Each literature figure of the design with the computed value beside it."""
        figs = self.figures()
        return [(r, figs[r.figure]) for r in self.design.reference]

    def to_dict(self) -> dict[str, Any]:
        """The stable JSON document (README, "check-design --json")."""
        p = self.design.platform
        a = self.actuation
        c = self.capability
        h = self.hover
        return {
            "name": p.name,
            "source": str(self.design.path),
            "n_quadrotors": p.n,
            "mass_kg": p.mbar,
            "com_m": p.x_c.tolist(),
            "inertia_kgm2": p.Jbar.tolist(),
            "rank": a.rank,
            "rank_rtol": RANK_RTOL,
            "singular_values": np.maximum(a.singular_values, 0.0).tolist(),
            "condition_number": a.condition_number,
            "fully_actuated": a.fully_actuated,
            "actuation_class": a.actuation_class,
            "unactuated_axis": None if a.unactuated_axis is None else a.unactuated_axis.tolist(),
            "noncollinear_triple": None
            if a.noncollinear_triple is None
            else [p.quadrotors[i].name for i in a.noncollinear_triple],
            "internal_force_dim": int(a.internal_forces.shape[1]),
            "hover": {
                "feasible": h.feasible,
                "thrust_N": h.thrust.tolist(),
                "thrust_pct": (100 * h.thrust_use).tolist(),
                "tilt_deg": np.degrees(h.tilt).tolist(),
                "joint_range_deg": np.degrees(p.joint_range).tolist(),
                "solver_status": h.status,
            },
            "max_payload_kg": c.max_payload_kg,
            "max_lateral_force_N": {
                "north": c.lateral_north_N,
                "east": c.lateral_east_N,
                "min_over_directions": c.lateral_min_N,
                "min_heading_deg": c.lateral_min_heading_deg,
            },
            "max_horizontal_force_N": c.horizontal_N,
            "max_torque_Nm": {ax: c.torque(ax) for ax in ("roll", "pitch", "yaw")},
            "max_torque_signed_Nm": None
            if c.torque_Nm is None
            else {ax: {"negative": v[0], "positive": v[1]} for ax, v in c.torque_Nm.items()},
            "hover_margin": c.margin.radius,
            "hover_margin_length_m": c.margin.length,
            "hover_margin_ray_check": None if not np.isfinite(c.margin.ray_check) else c.margin.ray_check,
            "reference": [
                {"figure": r.figure, "label": r.label, "value": r.value, "computed": v, "note": r.note}
                for r, v in self.reference_rows()
            ],
        }


def check_design(design: Design) -> DesignReport:
    """Analyse a loaded design (actuation, level hover, capability figures)."""
    p = design.platform
    return DesignReport(
        design=design,
        actuation=analyse_actuation(p),
        hover=SocpAllocator(p).solve(p.G()),
        capability=capability(p),
    )
