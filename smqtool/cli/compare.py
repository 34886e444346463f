"""``smqtool compare``: several designs side by side (capability figures, feasible sets, tasks).

Calls :func:`smqtool.studio.outputs.build_comparison` (the studio's own metric functions, so ``compare``
and ``design sweep`` give the same numbers); the document is
:func:`smqtool.report.documents.compare.compare_document`, the table
:func:`smqtool.report.compare.compare_table`, the ``--out`` files
:func:`smqtool.report.compare.write_compare_files`.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path
from typing import Annotated

import typer

from smqtool.cli._common import (
    DpiOpt,
    JsonOpt,
    SmqCommand,
    app,
    check_output_folder,
    emit,
)
from smqtool.limits import DEFAULT_DIRECTIONS, MAX_DIRECTIONS, MAX_GRID


@app.command("compare", cls=SmqCommand)
def compare_cmd(
    designs: Annotated[
        list[str], typer.Argument(help="Two or more design files or bundled design names (e.g. s3q-prototype).")
    ],
    task: Annotated[
        list[str] | None,
        typer.Option("--task", help="Task file or bundled task name to certify on every design. Repeatable."),
    ] = None,
    json_out: JsonOpt = False,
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
        int,
        typer.Option(
            "--directions", min=8, max=MAX_DIRECTIONS, help="Support directions per set for the feasible-set volumes."
        ),
    ] = DEFAULT_DIRECTIONS,
    grid: Annotated[
        int, typer.Option("--grid", min=2, max=MAX_GRID, help="Time-optimal retiming: grid intervals N.")
    ] = 200,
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
    if out is not None:
        check_output_folder(out)
    from smqtool.report.compare import compare_lines, write_compare_files
    from smqtool.report.documents.compare import compare_document
    from smqtool.studio.outputs import build_comparison, set_outlines
    from smqtool.trajectory.tasks.reader import resolve_task_path

    cmp, platforms, sets = build_comparison(list(designs), list(task or []), directions, grid, uncertainty, faults or 0)
    files = write_compare_files(cmp, [set_outlines(p) for p in platforms], out, dpi, sets) if out is not None else {}
    inputs = [("design", src) for src in cmp.sources] + [("task", resolve_task_path(t)) for t in task or []]
    emit(compare_document(cmp, files), json_out, partial(compare_lines, cmp, files, out), inputs=inputs)
