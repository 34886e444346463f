"""``smqtool compare``: several designs side by side (capability figures, feasible sets, tasks)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from smqtool.cli._common import (
    DpiOpt,
    SmqCommand,
    app,
    bad_option,
    check_output_folder,
    console,
    parse_dpi,
    print_inputs,
    print_json,
    safe,
)
from smqtool.cli.certify import DEFAULT_RATE

if TYPE_CHECKING:
    import numpy as np

    from smqtool.model.platform import Platform
    from smqtool.report.compare import Comparison, Row
    from smqtool.trajectory.tasks.task import Task
    from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets

#: Support directions per set for the feasible-set volumes: the studio's (studio/design_metrics.py).
DEFAULT_DIRECTIONS = 1000
#: Boundary points per outline in the set figure.
_OUTLINE_POINTS = 180


def _outlines(p: Platform) -> dict[str, np.ndarray]:
    """Boundary points of the N-E and N-D projections of U_f and U_tau (closed-form support points)."""
    import numpy as np

    from smqtool.wrenchset.support import projection_support_point

    th = np.linspace(0.0, 2 * np.pi, _OUTLINE_POINTS, endpoint=False)
    out = {}
    for block in ("force", "moment"):
        for plane, (a, b) in (("xy", (0, 1)), ("xz", (0, 2))):
            W = np.zeros((th.size, 3))
            W[:, a], W[:, b] = np.cos(th), np.sin(th)
            pts = projection_support_point(p, W, block)
            out[f"{block}:{plane}"] = pts[:, [a, b]]
    return out


def _task_figures(p: Platform, tk: Task, grid: int) -> dict[str, tuple[float | bool | None, str]]:
    """Certified?, alpha and time-optimal duration of one task: the studio's task metrics (one path, one default)."""
    from smqtool.studio.design_metrics import task_value
    from smqtool.studio.spec import TaskOptions

    opt = TaskOptions(rate_hz=DEFAULT_RATE, grid=grid)
    out: dict[str, tuple[float | bool | None, str]] = {}
    for q in ("certified", "alpha", "time_optimal_s"):
        v = task_value(p, tk, q, opt)
        note = "n/a (no path to retime)" if v is None else ("inf: impossible" if v == float("inf") else "")
        out[q] = (v, note)
    return out


def _robust_rows(design: Any, uncertainty: str | None, faults: int) -> dict[str, tuple[Any, str]]:
    """The worst-case and failure rows of one design, by the studio's metric functions (one path)."""
    from smqtool.report.compare import FAULT_ROWS, ROBUST_ROWS
    from smqtool.robust.faults import analyse_faults
    from smqtool.studio.robust_metrics import robust_values

    out: dict[str, tuple[Any, str]] = {}
    if uncertainty is not None:
        vals = robust_values(design, tuple(k for k, _, _ in ROBUST_ROWS), uncertainty)
        out |= {k: (v, "" if v is not None else "n/a (cannot hover at some vertex)") for k, v in vals.items()}
    if faults:
        fa = analyse_faults(design.platform, faults)
        worst = fa.worst()
        for key, _, _ in FAULT_ROWS:
            v = fa.fault_tolerant if key == "fault_tolerant" else worst[key.split(".")[1]]["min"]
            out[key] = (v, "" if v is not None else "n/a (cannot hover after some failure)")
    return out


def build_comparison(
    designs: list[str],
    tasks: list[str],
    directions: int,
    grid: int,
    uncertainty: str | None = None,
    faults: int = 0,
) -> tuple[Comparison, list[Any], list[FeasibleSets]]:
    """Compute every row of the comparison; also returns the platforms and their feasible sets (for the figures).

    ``uncertainty`` (a file) adds the worst-case rows, ``faults`` (1 or 2) the failure rows.
    """
    from smqtool.io.loader import load_design
    from smqtool.report.compare import FAULT_ROWS, FIGURE_ROWS, ROBUST_ROWS, TASK_ROWS, Comparison, Row
    from smqtool.studio.design_metrics import metric_sets, set_volumes
    from smqtool.trajectory.tasks.task import load_task
    from smqtool.wrenchset.assessment import assess_design

    loaded = [load_design(d) for d in designs]
    tks = [load_task(t) for t in tasks]
    per: list[dict[str, tuple[Any, str]]] = []
    all_sets = []
    for d in loaded:
        a = assess_design(d, hover="fast")
        figs = a.figures()
        vals: dict[str, tuple[Any, str]] = {
            k: (figs.get(k), "" if k in figs else "n/a (cannot hover)") for k, _, _ in FIGURE_ROWS
        }
        all_sets.append(metric_sets(d.platform, directions))
        vals.update({k: (v, "" if v else "flat set (volume 0)") for k, v in set_volumes(all_sets[-1]).items()})
        for tk in tks:
            for k, v in _task_figures(d.platform, tk, grid).items():
                vals[f"tasks.{tk.name}.{k}"] = v
        vals.update(_robust_rows(d, uncertainty, faults))
        per.append(vals)
    rows: list[Row] = []
    keys = [(k, lab, b) for k, lab, b in FIGURE_ROWS]
    keys += list(ROBUST_ROWS) if uncertainty is not None else []
    keys += list(FAULT_ROWS) if faults else []
    keys += [(f"tasks.{tk.name}.{k}", f"{tk.name}: {lab}", b) for tk in tks for k, lab, b in TASK_ROWS]
    for key, label, better in keys:
        rows.append(Row(key, label, better, tuple(v[key][0] for v in per), tuple(v[key][1] for v in per)))
    names = tuple(d.platform.name for d in loaded)
    cmp = Comparison(names, tuple(str(d.path) for d in loaded), tuple(tk.name for tk in tks), tuple(rows))
    return cmp, [d.platform for d in loaded], all_sets


def write_report(
    cmp: Comparison, platforms: list[Any], out: Path, dpi: int | None = None, sets: list[FeasibleSets] | None = None
) -> dict[str, str]:
    """Write ``compare.html``, ``compare.json``, ``sets.png`` and one bar chart per numeric figure into ``out``.

    Figures at ``dpi`` (default 90). With ``sets`` (one per design), ``compare.html`` also holds the
    sets overlaid in rotatable 3-D, a legend toggle per design (:func:`smqtool.report.interactive.compare_view`).
    Returns every file written: ``html``, ``json``, ``sets`` and ``bar <row key>`` (``bar-<row key>.png``) -> path.
    """
    from smqtool._atomic import write_text_atomic
    from smqtool.report.compare import compare_doc, compare_html, plot_bars, plot_set_outlines
    from smqtool.report.figure_io import save_figure
    from smqtool.report.interactive import compare_view
    from smqtool.report.serialize import dumps

    out.mkdir(parents=True, exist_ok=True)
    bars: dict[str, str] = {}
    for row in cmp.rows:
        if any(isinstance(v, int | float) and not isinstance(v, bool) for v in row.values):
            name = "bar-" + row.key.replace(".", "-").replace("/", "-") + ".png"
            save_figure(plot_bars(cmp, row), out / name, dpi=dpi or 90)
            bars[row.key] = name
    save_figure(plot_set_outlines(cmp.designs, [_outlines(p) for p in platforms]), out / "sets.png", dpi=dpi or 90)
    write_text_atomic(out / "compare.json", dumps(compare_doc(cmp)) + "\n")
    view = compare_view(cmp.designs, sets) if sets is not None else None
    html_path = write_text_atomic(out / "compare.html", compare_html(cmp, bars, "sets.png", view))
    files = {"html": str(html_path), "json": str(out / "compare.json"), "sets": str(out / "sets.png")}
    return files | {f"bar {key}": str(out / name) for key, name in bars.items()}


@app.command("compare", cls=SmqCommand)
def compare_cmd(
    designs: Annotated[
        list[str], typer.Argument(help="Two or more design files or bundled design names (e.g. s3q-prototype).")
    ],
    task: Annotated[
        list[str] | None,
        typer.Option("--task", help="Task file or bundled task name to certify on every design. Repeatable."),
    ] = None,
    json_out: Annotated[
        bool, typer.Option("--json", help="Print the comparison as JSON (stable keys, see README).")
    ] = False,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            help="Write here: compare.html (the table, every figure and the sets overlaid in rotatable 3-D, one "
            "legend toggle per design; one file with plotly.js inline), compare.json, sets.png (the force and "
            "moment sets) and bar-<row key>.png, one bar chart per numeric row; the command lists every file.",
        ),
    ] = None,
    directions: Annotated[
        int, typer.Option("--directions", help="Support directions per set for the feasible-set volumes (8 to 50000).")
    ] = DEFAULT_DIRECTIONS,
    grid: Annotated[int, typer.Option("--grid", help="Time-optimal retiming: grid intervals N (2 to 20000).")] = 200,
    dpi: DpiOpt = None,
    uncertainty: Annotated[
        str | None,
        typer.Option("--uncertainty", help="Uncertainty file (or bundled name): add the worst-case rows."),
    ] = None,
    faults: Annotated[
        int | None, typer.Option("--faults", min=1, max=2, help="Add the worst-failure rows (1 or 2 at once).")
    ] = None,
) -> None:
    """Compare designs side by side, figure by figure.

    Every check-design figure, feasible-set volumes, hover margins and task results.
    """
    if len(designs) < 2:
        raise bad_option("DESIGNS", f"give at least two designs to compare, got {len(designs)}")
    if len(set(designs)) != len(designs):
        raise bad_option("DESIGNS", "a design is given twice")
    from smqtool.trajectory.topp.reachability import MAX_GRID
    from smqtool.wrenchset.polytopes.force_moment_sets import MAX_DIRECTIONS

    if not 8 <= directions <= MAX_DIRECTIONS:
        raise bad_option("--directions", f"must be in [8, {MAX_DIRECTIONS}], got {directions}")
    if not 2 <= grid <= MAX_GRID:
        raise bad_option("--grid", f"must be in [2, {MAX_GRID}], got {grid}")
    n_dpi = parse_dpi(dpi)
    if out is not None:
        check_output_folder(out)
    unc = None
    if uncertainty is not None:
        from smqtool.robust.uncertainty_file import load_uncertainty

        unc = load_uncertainty(uncertainty).source  # a bad file: exit 2 before any work
    cmp, platforms, sets = build_comparison(list(designs), list(task or []), directions, grid, unc, faults or 0)
    from smqtool.report.compare import compare_doc, compare_table

    files = write_report(cmp, platforms, out, n_dpi, sets) if out is not None else {}
    if json_out:
        doc = compare_doc(cmp)
        doc["outputs"] = files
        print_json(doc)
    else:
        from smqtool.trajectory.tasks.reader import resolve_task_path

        print_inputs([("design", src) for src in cmp.sources] + [("task", resolve_task_path(t)) for t in task or []])
        console.print(compare_table(cmp))
        if files:
            names = ", ".join(Path(f).name for f in files.values())
            console.print(safe(f"wrote {len(files)} files into {out}: {names}"), soft_wrap=True)
