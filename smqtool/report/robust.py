"""Tables of ``check-design --uncertainty`` and ``--faults``: worst cases with their witness, failure cases.

The figures come from :func:`smqtool.robust.figures.robust_capability` and
:func:`smqtool.robust.faults.analyse_faults`; this module only presents them. :func:`design_check_tables`
is every table ``check-design`` prints.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from rich.markup import escape
from rich.table import Table

from smqtool.report.design import LABELS, PlainTable, design_tables, fmt_vector
from smqtool.robust.faults import FaultAnalysis
from smqtool.robust.figures import RobustCapability
from smqtool.robust.vertices import Vertex
from smqtool.wrenchset.assessment import DesignAssessment

if TYPE_CHECKING:
    from smqtool.robust.design_check import DesignCheck

__all__ = ["design_check_tables", "fault_table", "robust_table", "robust_time_optimal_line", "witness_text"]


def witness_text(v: Vertex | None) -> str:
    """One line for a witness vertex: mass scale, payload and disturbance (only what is not nominal)."""
    if v is None:
        return ""
    parts = []
    if v.mass_scale != 1.0:
        parts.append(f"mass x{v.mass_scale:g}")
    if v.payload_kg:
        parts.append(f"payload {v.payload_kg:g} kg at {fmt_vector(v.payload_com_m, 3)} m")
    if v.force_N.any():
        parts.append(f"force {fmt_vector(v.force_N, 2)} N")
    if v.torque_Nm.any():
        parts.append(f"torque {fmt_vector(v.torque_Nm, 2)} N m")
    return ", ".join(parts) or "nominal loads"


def robust_time_optimal_line(r: Mapping[str, Any]) -> str:
    """One line (no markup): the robust time-optimal retiming (``robust.time_optimal`` of the JSON)."""
    head = f"robust time optimal ({r['uncertainty']}"
    if not r["retimed"]:
        return f"{head}): {r['reason']}"
    nom = r["nominal_duration_s"]
    vs = f" (nominal time optimal {nom:.3f} s, x{r['ratio_to_nominal']:.3f})" if nom else ""
    w = r["witness"]
    parts = [f"payload {w['payload_kg']:g} kg at {w['payload_com_m']}"] if w["payload_kg"] else []
    parts += [f"mass x{w['mass_scale']:g}"] if w["mass_scale"] != 1.0 else []
    parts += [f"force {w['disturbance_force_N']} N"] if any(w["disturbance_force_N"]) else []
    parts += [f"torque {w['disturbance_torque_Nm']} N m"] if any(w["disturbance_torque_Nm"]) else []
    verdict = r["retimed_verdict"] or f"not checked ({r['retimed_error']})"
    return (
        f"{head}, {r['vertices']} vertices, exact): {r['duration_s']:.3f} s{vs} on a {r['grid_intervals']}-interval "
        f"grid; binding vertex: {', '.join(parts) or 'nominal loads'}; written task at {r['check_samples']} "
        f"samples, every vertex: {verdict}"
    )


def robust_table(rep: DesignAssessment, rob: RobustCapability) -> Table:
    """Nominal and worst-case figure side by side, with the witness of each worst case."""
    u = rob.uncertainty
    title = (
        f"Worst case over {escape(u.name)} ({rob.n_vertices} vertices, exact; thrust and joint ranges at "
        f"their lowest corner)"
    )
    t = PlainTable(title=title, title_justify="left")
    for col, just in (("figure", "left"), ("nominal", "right"), ("worst case", "right"), ("witness", "left")):
        t.add_column(col, justify=just)
    nominal = rep.reference_figures()
    for key, fig in rob.figures.items():
        nom = nominal.get(key)
        shown = f"n/a ({fig.reason})" if fig.value is None else f"{fig.value:.3f}"
        label = LABELS.get(key, "hover margin [N]" if key == "hover_margin" else key)
        t.add_row(label, "n/a" if nom is None else f"{nom:.3f}", shown, escape(witness_text(fig.witness)))
    return t


def fault_table(fa: FaultAnalysis) -> Table:
    """One row per failure case, with what it loses in words, and the verdict as the title."""
    verdict = "fault tolerant" if fa.fault_tolerant else "NOT fault tolerant"
    plural = "failure" if fa.count == 1 else "failures"
    t = PlainTable(title=f"After {fa.count} {plural}: {verdict}: {escape(fa.reason)}", title_justify="left")
    for col in ("failed", "rank", "hover", "margin [N]", "payload [kg]", "min lateral [N]", "lost"):
        t.add_column(col, justify="left" if col in ("failed", "lost") else "right")
    for c in fa.cases:
        lat = "n/a" if c.min_lateral_N is None else f"{c.min_lateral_N:.3f}"
        t.add_row(
            escape(", ".join(c.failed)),
            str(c.rank),
            "yes" if c.hover_feasible else "no",
            f"{c.hover_margin:.3f}",
            f"{c.max_payload_kg:.3f}",
            lat,
            escape(c.lost),
        )
    return t


def design_check_tables(c: DesignCheck) -> list[object]:
    """What ``check-design`` prints: the design's tables (:func:`smqtool.report.design.design_tables`), then
    the worst cases (:func:`robust_table`, ``--uncertainty``) and the failure cases (:func:`fault_table`)."""
    tables: list[object] = design_tables(c.assessment)
    tables += [robust_table(c.assessment, c.robust)] if c.robust is not None else []
    return tables + ([fault_table(c.faults)] if c.faults is not None else [])
