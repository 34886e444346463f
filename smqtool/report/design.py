"""Presentation of a design assessment: the rich tables of ``smqtool check-design``.

The figures are computed by :func:`smqtool.wrenchset.assessment.assess_design`;
this module only lays them out (:func:`design_tables` returns renderables, the
CLI prints them).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from rich.markup import escape
from rich.table import Table

from smqtool.model.actuation import RANK_RTOL
from smqtool.registry import REQUIREMENTS, labels
from smqtool.wrenchset.assessment import DesignAssessment

__all__ = ["REQUIREMENTS", "PlainTable", "design_tables", "fmt_vector"]

#: Row labels of the capability table, by figure key (the figure registry's).
LABELS = labels()


def fmt_vector(v: Sequence[float] | np.ndarray, nd: int = 3) -> str:
    """``[a, b, c]`` with ``nd`` decimals and no ``-0.000``."""
    arr = np.asarray(v, dtype=float) + 0.0
    return "[" + ", ".join(f"{x:.{nd}f}".replace("-0." + "0" * nd, "0." + "0" * nd) for x in arr) + "]"


class PlainTable(Table):
    """A rich table whose cells are plain text (unit brackets like [kg] are not markup)."""

    def add_row(self, *cells: object, **kw: object) -> None:
        super().add_row(*(escape(str(c)) for c in cells), **kw)  # type: ignore[arg-type]

    def add_column(self, header: str = "", *a: object, **kw: object) -> None:  # type: ignore[override]
        super().add_column(escape(header), *a, **kw)  # type: ignore[arg-type]


def _mass_table(rep: DesignAssessment) -> Table:
    p, a = rep.platform, rep.actuation
    t = PlainTable(title="Mass properties and B(d)", show_header=False, title_justify="left")
    t.add_column("quantity")
    t.add_column("value")
    t.add_row("quadrotors n", str(p.n))
    t.add_row("total mass mbar [kg]", f"{p.mbar:.4f}")
    t.add_row("system CoM x_c, F_O [m]", fmt_vector(p.x_c, 4))
    t.add_row("Jbar diagonal, about x_c [kg m²]", fmt_vector(np.diag(p.Jbar), 4))
    t.add_row("rank B(d)", f"{a.rank}  (singular values > {RANK_RTOL:g}·σ_max)")
    t.add_row("singular values", fmt_vector(np.maximum(a.singular_values, 0.0), 4))
    t.add_row("condition number", f"{a.condition_number:.4g}")
    t.add_row("actuation class", a.actuation_class)
    if a.noncollinear_triple is not None:
        t.add_row("non-collinear triple (Prop. 1)", ", ".join(p.quadrotors[i].name for i in a.noncollinear_triple))
    elif a.line_direction is not None and a.line_point is not None:
        t.add_row("all points on the line", f"{fmt_vector(a.line_point, 3)} + s·{fmt_vector(a.line_direction, 3)}")
    t.add_row("internal-force dimension dim null(B)", str(a.internal_forces.shape[1]))
    return t


def _hover_table(rep: DesignAssessment) -> Table:
    p, h = rep.platform, rep.hover
    ht = PlainTable(
        title=f"Hover at level attitude: {'FEASIBLE' if h.feasible else 'INFEASIBLE'} "
        + (
            f"(min-norm SOCP (9)-(12), {h.status})"
            if h.solver == "socp"
            else f"(min-norm (9)-(12), {h.solver}: {h.status})"
        ),
        title_justify="left",
    )
    for col in ("quadrotor", "thrust [N]", "% of max", "tilt [deg]", "joint range [deg]"):
        ht.add_column(col, justify="right")
    for i, q in enumerate(p.quadrotors):
        if h.feasible:
            ht.add_row(
                q.name,
                f"{h.thrust[i]:.3f}",
                f"{100 * h.thrust_use[i]:.1f}",
                f"{np.degrees(h.tilt[i]):.2f}",
                f"{np.degrees(q.joint_range):.1f}",
            )
        else:
            ht.add_row(q.name, "—", "—", "—", f"{np.degrees(q.joint_range):.1f}")
    return ht


def _capability_table(rep: DesignAssessment) -> Table:
    m = rep.capability.margin
    ct = PlainTable(title="Capability (level hover; definitions in docs/check-design.md)", title_justify="left")
    ct.add_column("figure")
    ct.add_column("computed", justify="right")
    refs = {r.figure: r for r, _ in rep.reference_rows()}
    if refs:
        ct.add_column("reference", justify="right")
        ct.add_column("source")
    labels = dict(LABELS, hover_margin=f"hover margin, L = {m.length:.3f} m [N]")
    for key, val in rep.reference_figures().items():
        shown = "n/a (cannot hover)" if val is None else f"{val:.3f}"
        if key == "hover_margin" and np.isfinite(m.lower) and val is not None:
            shown += "  (outside: distance to the set)" if val < 0 else f"  (certified >= {m.lower:.3f})"
        if key == "max_payload_kg" and val is not None and val < 0:
            shown = f"{val:.3f}  (remove {-val:.3f} kg to hover)"
        if any(f.startswith(key) for f in rep.capability.reference_solver):
            shown += "  (reference SOCP)"
        row = [labels[key], shown]
        if refs:
            r = refs.get(key)
            row += ["", ""] if r is None else [f"{r.value:g}", r.label + (f" ({r.note})" if r.note else "")]
        ct.add_row(*row)
    return ct


def design_tables(rep: DesignAssessment) -> list[object]:
    """The renderables of ``check-design`` (heading line, then the three tables), in print order."""
    p = rep.platform
    head = f"[bold]{escape(p.name)}[/bold] — {escape(p.description)}  ({escape(str(rep.source))})"
    return [head, _mass_table(rep), _hover_table(rep), _capability_table(rep)]
