"""Assessment of one design: actuation, level hover, capability figures (Sections II, III-A).

:func:`assess_design` computes everything ``smqtool check-design`` reports and
returns a frozen :class:`DesignAssessment`; :meth:`DesignAssessment.to_dict`
is the stable ``check-design --json`` document (keys in the README) and
:meth:`DesignAssessment.figures` the flat table of its scalar figures (used by
the design studio for metrics and constraints). Presentation lives in
:mod:`smqtool.report.design`.

Hover allocation (``hover=``):

``"fast"`` (default, what ``check-design`` prints)
    The fastest exact allocator (:func:`smqtool.allocation.allocate`, dual
    Newton or the S2Q closed form) with its own certificate; no cvxpy. This is
    also the hot path of the design studio.
``"socp"``
    The cvxpy SOCP reference of (9)-(12), imported on first use; the tests
    compare the two. Its solution is accurate to Clarabel's default tolerances
    only: its tilt angles differ from the exact ones by up to 7e-9 relative on
    the bundled designs (releases before 0.2 printed these).

The capability figures use the fast ray shooter (:func:`smqtool.wrenchset.figures.capability`),
which hands a ray to the reference SOCP only when it cannot close its bracket.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from smqtool.allocation import allocate
from smqtool.allocation.result import AllocationResult, AllocationStatus
from smqtool.errors import ArgumentError, SolverError
from smqtool.io.loader import Design, ReferenceFigure
from smqtool.model.actuation import RANK_RTOL, ActuationAnalysis
from smqtool.model.platform import Platform
from smqtool.registry import REQUIREMENTS, flatten
from smqtool.wrenchset.figures import AXES, CANNOT_HOVER, Capability, capability

__all__ = ["HOVER_SOLVERS", "REQUIREMENTS", "DesignAssessment", "assess_design", "flatten"]  # the last two: registry

#: Values of ``hover=`` (module docstring).
HOVER_SOLVERS = ("socp", "fast")


@dataclass(frozen=True)
class DesignAssessment:
    """Everything ``check-design`` reports about one design.

    Attributes
    ----------
    platform : Platform
    source : str or None
        The design file it was loaded from (None for a platform built in code).
    reference : tuple of ReferenceFigure
        Literature figures of the design (empty for a platform built in code).
    actuation : ActuationAnalysis
    hover : AllocationResult
        Minimum-norm allocation (9)-(12) of G at level attitude.
    capability : Capability
    """

    platform: Platform
    source: str | None
    reference: tuple[ReferenceFigure, ...]
    actuation: ActuationAnalysis
    hover: AllocationResult
    capability: Capability

    def reference_figures(self) -> dict[str, float | None]:
        """Figures comparable to literature, keyed like :data:`smqtool.io.loader.REFERENCE_FIGURES`."""
        c = self.capability
        return {
            "mass_kg": self.platform.mbar,
            "max_payload_kg": c.max_payload_kg,
            "max_lateral_force_N.north": c.lateral_north_N,
            "max_lateral_force_N.east": c.lateral_east_N,
            "max_lateral_force_N.min_over_directions": c.lateral_min_N,
            "max_horizontal_force_N": c.horizontal_N,
            "max_torque_Nm.roll": c.torque("roll"),
            "max_torque_Nm.pitch": c.torque("pitch"),
            "max_torque_Nm.yaw": c.torque("yaw"),
            "hover_margin": c.margin.value,
        }

    def figures(self) -> dict[str, float | bool | int]:
        """Every scalar figure of :meth:`to_dict` by its dotted JSON name (e.g. ``max_torque_Nm.roll``).

        Lists (thrusts, singular values...) and text are left out, and so are figures that do
        not exist for this design (the hovering figures of a design that cannot hover are
        absent, never NaN): check ``hover.feasible``.
        """
        flat = flatten(_without_lists(self.to_dict()))
        return {k: v for k, v in flat.items() if isinstance(v, bool | int | float)}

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
        figs = self.reference_figures()
        return [(r, figs[r.figure]) for r in self.reference]

    def to_dict(self) -> dict[str, Any]:
        """The stable JSON document (README, "check-design --json")."""
        p = self.platform
        a = self.actuation
        c = self.capability
        h = self.hover
        m = c.margin
        return {
            "name": p.name,
            "source": self.source,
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
            "max_torque_Nm": {ax: c.torque(ax) for ax in AXES},
            "max_torque_signed_Nm": None
            if c.torque_Nm is None
            else {ax: {"negative": v[0], "positive": v[1]} for ax, v in c.torque_Nm.items()},
            "hover_margin": m.value,
            "hover_margin_length_m": m.length,
            "hover_margin_ray_check": None if not np.isfinite(m.ray) else m.ray,
            "hover_margin_lower_bound": None if not np.isfinite(m.lower) else m.lower,
            "hover_margin_stationarity": None if not np.isfinite(m.stationarity) else m.stationarity,
            "reference_solver_figures": list(c.reference_solver),
            "unavailable": {}
            if h.feasible
            else {key: CANNOT_HOVER for key in ("max_lateral_force_N", "max_torque_Nm", "max_torque_signed_Nm")},
            "reference": [
                {"figure": r.figure, "label": r.label, "value": r.value, "computed": v, "note": r.note}
                for r, v in self.reference_rows()
            ],
        }


def _without_lists(doc: dict[str, Any]) -> dict[str, Any]:
    """The document without its lists (per-quadrotor values, vectors): the scalar figures stay."""
    return {k: _without_lists(v) if isinstance(v, dict) else v for k, v in doc.items() if not isinstance(v, list)}


def _hover(platform: Platform, hover: str) -> AllocationResult:
    if hover == "fast":
        return allocate(platform, platform.G())
    from smqtool.allocation.socp_cvxpy import SocpAllocator  # optional heavy dependency (cvxpy)

    return SocpAllocator(platform).solve(platform.G())


def assess_design(design_or_platform: Design | Platform, *, hover: str = "fast") -> DesignAssessment:
    """Assess a design: actuation, level hover, capability figures.

    Parameters
    ----------
    design_or_platform : Design or Platform
        A loaded design (its file and literature figures are reported too) or a platform.
    hover : {"socp", "fast"}
        Hover allocator (module docstring). The capability figures do not depend on it.

    Returns
    -------
    DesignAssessment

    Raises
    ------
    ArgumentError
        Unknown ``hover``.
    SolverError
        A ray or allocation could not be decided (never seen on the bundled designs).
    """
    if hover not in HOVER_SOLVERS:
        raise ArgumentError("hover", f"must be one of {', '.join(HOVER_SOLVERS)}, not {hover!r}")
    if isinstance(design_or_platform, Design):
        p = design_or_platform.platform
        source: str | None = str(design_or_platform.path)
        reference = tuple(design_or_platform.reference)
    else:
        p, source, reference = design_or_platform, None, ()
    h = _hover(p, hover)
    if h.status is AllocationStatus.UNDECIDED:  # the fast allocator already handed it to the SOCP
        raise SolverError(f"figure hover: the allocation of G could not be decided ({h.reason})")
    lam = None
    if h.feasible:
        # the certified margin bound needs an allocation of G inside the sectors: the fast
        # allocator's (exact) one, else the SOCP's
        fast = h if hover == "fast" else allocate(p, p.G())
        lam = fast.Lambda if fast.feasible else h.Lambda
    cap = capability(p, lam)
    return DesignAssessment(p, source, reference, p.actuation, h, cap)
