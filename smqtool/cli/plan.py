"""``smqtool plan``: a certified, time-optimised trajectory through a route's waypoints and corridor.

Calls :func:`smqtool.planning.plan.plan_route` on the inputs of
:func:`smqtool.planning.inputs.load_plan_inputs`; the document is
:func:`smqtool.report.documents.plan.plan_document`, the figure
:func:`smqtool.report.plan_plot.write_plan_plot`, the lines :func:`smqtool.report.plan_plot.plan_lines`.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path
from typing import Annotated

import typer

from smqtool.cli._common import (
    EXIT_VERDICT,
    DpiOpt,
    SmqCommand,
    app,
    check_output_folder,
    emit,
    print_inputs,
    print_json,
    stop,
)
from smqtool.errors import InfeasibleError


@app.command("plan", cls=SmqCommand)
def plan_cmd(
    design: Annotated[str, typer.Argument(help="Design YAML file, or the name of a bundled design.")],
    route: Annotated[str, typer.Argument(help="Route YAML file, or the name of a bundled route (designs/routes).")],
    out: Annotated[
        Path | None,
        typer.Option(
            "--out", help="Folder for the task, its CSVs and the plot (default smqtool-out/plan_<design>_<route>)."
        ),
    ] = None,
    json_out: Annotated[
        bool, typer.Option("--json", help="Print the result as JSON (keys in docs/planning.md).")
    ] = False,
    uncertainty: Annotated[
        str | None,
        typer.Option("--uncertainty", help="Uncertainty file (or bundled name): plan against every vertex of the set."),
    ] = None,
    dpi: DpiOpt = None,
) -> None:
    """Plan a certified trajectory through a route (exit 1 if none).

    Passes the waypoints within their tolerances inside the corridor, time-optimised under the exact sets;
    writes <route>-planned.yaml (+ CSVs, certify-trajectory accepts it) and <route>-planned.png.
    """
    if out is not None:
        check_output_folder(out)
    from smqtool.planning.inputs import load_plan_inputs
    from smqtool.planning.plan import plan_route
    from smqtool.report.documents.plan import plan_document, unflyable_document
    from smqtool.report.plan_plot import plan_lines, write_plan_plot
    from smqtool.report.preflight import default_out_dir

    p = load_plan_inputs(design, route, uncertainty)  # exit 2 before any output
    out = out or default_out_dir("plan", "rigid", p.platform.name, p.route.name)
    check_output_folder(out)
    if not json_out:
        print_inputs(p.files)
    try:
        res = plan_route(p.platform, p.route, out, p.uncertainty)
    except InfeasibleError as exc:
        if json_out:
            print_json(unflyable_document(p.route.name, p.platform.name, str(exc)))
        stop(EXIT_VERDICT, f"cannot fly: {exc}")
    doc = plan_document(res, write_plan_plot(res, p.route, out, dpi))
    why = f"not certified: {res.reason}"
    emit(doc, json_out, partial(plan_lines, doc), ok=res.certified, why=why, highlight=False, soft_wrap=True)
