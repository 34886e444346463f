"""``smqtool check-design``: is a design fully actuated, can it hover, what can it carry and push."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from smqtool.cli._common import EXIT_VERDICT, app, bad_option, console, err_console, print_json
from smqtool.design.loader import load_design

if TYPE_CHECKING:
    from smqtool.report.design import DesignReport

#: Names accepted by ``--require`` (kept here so that --help needs no solver import).
REQUIREMENTS = ("full-actuation", "hover")


def _fmt(v: list[float] | np.ndarray, nd: int = 3) -> str:
    arr = np.asarray(v, dtype=float) + 0.0  # no "-0.000"
    return "[" + ", ".join(f"{x:.{nd}f}".replace("-0." + "0" * nd, "0." + "0" * nd) for x in arr) + "]"


class _T(Table):
    """A rich table whose cells are plain text (unit brackets like [kg] are not markup)."""

    def add_row(self, *cells: object, **kw: object) -> None:  # type: ignore[override]
        super().add_row(*(escape(str(c)) for c in cells), **kw)  # type: ignore[arg-type]

    def add_column(self, header: str = "", *a: object, **kw: object) -> None:  # type: ignore[override]
        super().add_column(escape(header), *a, **kw)  # type: ignore[arg-type]


def _render(rep: DesignReport) -> None:
    p = rep.design.platform
    a = rep.actuation
    c = rep.capability
    console.print(f"[bold]{escape(p.name)}[/bold] — {escape(p.description)}  ({escape(str(rep.design.path))})")

    t = _T(title="Mass properties and B(d)", show_header=False, title_justify="left")
    t.add_column("quantity")
    t.add_column("value")
    t.add_row("quadrotors n", str(p.n))
    t.add_row("total mass mbar [kg]", f"{p.mbar:.4f}")
    t.add_row("system CoM x_c, F_O [m]", _fmt(p.x_c, 4))
    t.add_row("Jbar diagonal, about x_c [kg m²]", _fmt(np.diag(p.Jbar), 4))
    t.add_row("rank B(d)", f"{a.rank}  (singular values > {1e-9:g}·σ_max)")
    t.add_row("singular values", _fmt(np.maximum(a.singular_values, 0.0), 4))
    t.add_row("condition number", f"{a.condition_number:.4g}")
    t.add_row("actuation class", a.actuation_class)
    if a.noncollinear_triple is not None:
        t.add_row("non-collinear triple (Prop. 1)", ", ".join(p.quadrotors[i].name for i in a.noncollinear_triple))
    elif a.line_direction is not None:
        t.add_row("all points on the line", f"{_fmt(a.line_point, 3)} + s·{_fmt(a.line_direction, 3)}")
    t.add_row("internal-force dimension dim null(B)", str(a.internal_forces.shape[1]))
    console.print(t)

    h = rep.hover
    ht = _T(
        title=f"Hover at level attitude: {'FEASIBLE' if h.feasible else 'INFEASIBLE'} "
        f"(min-norm SOCP (9)-(12), {h.status})",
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
    console.print(ht)

    ct = _T(title="Capability (level hover; definitions in the README)", title_justify="left")
    ct.add_column("figure")
    ct.add_column("computed", justify="right")
    refs = {r.figure: (r, v) for r, v in rep.reference_rows()}
    if refs:
        ct.add_column("reference", justify="right")
        ct.add_column("source")
    labels = {
        "mass_kg": "total mass [kg]",
        "max_payload_kg": "max payload at CoM [kg]",
        "max_lateral_force_N.north": "max lateral force, North [N]",
        "max_lateral_force_N.east": "max lateral force, East [N]",
        "max_lateral_force_N.min_over_directions": "max lateral force, min over directions [N]",
        "max_horizontal_force_N": "max horizontal force, any vertical force [N]",
        "max_torque_Nm.roll": "max pure torque, roll (N axis) [N m]",
        "max_torque_Nm.pitch": "max pure torque, pitch (E axis) [N m]",
        "max_torque_Nm.yaw": "max pure torque, yaw (D axis) [N m]",
        "hover_margin": f"hover margin, L = {c.margin.length:.3f} m [N]",
    }
    for key, val in rep.figures().items():
        row = [labels[key], "n/a (cannot hover)" if val is None else f"{val:.3f}"]
        if refs:
            if key in refs:
                r, _ = refs[key]
                row += [f"{r.value:g}", r.label + (f" ({r.note})" if r.note else "")]
            else:
                row += ["", ""]
        ct.add_row(*row)
    console.print(ct)


@app.command("check-design")
def check_design_cmd(
    design: Annotated[
        str, typer.Argument(help="Design YAML file, or the name of a bundled design (e.g. s3q-prototype).")
    ],
    json_out: Annotated[
        bool, typer.Option("--json", help="Print the report as JSON (stable keys, see README).")
    ] = False,
    require: Annotated[
        list[str] | None,
        typer.Option(
            "--require",
            help="Exit 1 unless the design meets this requirement: 'full-actuation' (rank B = 6) or "
            "'hover' (level hover feasible). Repeatable.",
        ),
    ] = None,
) -> None:
    """Report mass properties, B(d) rank and actuation class, hover allocation and capability figures."""
    required = list(require or [])
    for r in required:
        if r not in REQUIREMENTS:
            raise bad_option("--require", f"unknown requirement {r!r} (one of: {', '.join(REQUIREMENTS)})")
    design_obj = load_design(design)  # validates before the solver stack is imported
    from smqtool.report.design import check_design

    rep = check_design(design_obj)
    if json_out:
        doc = rep.to_dict()
        doc["requirements"] = {r: r not in rep.failed_requirements(required) for r in required}
        print_json(doc)
    else:
        _render(rep)
    failed = rep.failed_requirements(required)
    if failed:
        err_console.print(f"requirement not met: {', '.join(failed)}")
        raise typer.Exit(EXIT_VERDICT)
