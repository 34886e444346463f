"""``smqtool check-design``: is a design fully actuated, can it hover, what can it carry and push.

Calls :func:`smqtool.robust.design_check.check_design` (the assessment, with ``--uncertainty`` and
``--faults`` the worst cases and the failure cases); the document is
:func:`smqtool.report.documents.check_design.design_check_document`, the tables
:func:`smqtool.report.robust.design_check_tables`.
"""

from __future__ import annotations

from functools import partial
from typing import Annotated

import typer

from smqtool.cli._common import DesignArg, JsonOpt, SmqCommand, app, emit, err_console, safe, verdict
from smqtool.io.loader import load_design
from smqtool.report.documents.requirements import split_requirements


@app.command("check-design", cls=SmqCommand)
def check_design_cmd(
    design: DesignArg,
    json_out: JsonOpt = False,
    require: Annotated[
        list[str] | None,
        typer.Option(
            "--require",
            help="Exit 1 unless the design meets this requirement: 'full-actuation' (rank B = 6), "
            "'hover' (level hover feasible), or a threshold FIGURE<op>VALUE on any number of --json "
            "(op: >= <= > < == !=; nested keys with dots), e.g. 'max_payload_kg>=1.5'. Repeatable.",
        ),
    ] = None,
    uncertainty: Annotated[
        str | None,
        typer.Option(
            "--uncertainty",
            help="Uncertainty file (or bundled name, e.g. s3q-payload-1kg): every figure also as its exact worst "
            "case over the set, with the vertex that attains it (JSON: robust, robust.witness).",
        ),
    ] = None,
    faults: Annotated[
        int | None,
        typer.Option(
            "--faults",
            min=1,
            max=2,
            help="Assess every failure of 1 (or 2) quadrotors: rank, hover, margin, payload, what is lost "
            "(JSON: faults, fault_tolerant). Default: the uncertainty file's faults.count.",
        ),
    ] = None,
) -> None:
    """Check a design: actuation, hover, capability figures.

    Mass properties, B(d) rank and actuation class, the hover allocation and the capability figures;
    with --uncertainty their worst cases, with --faults what survives a failed quadrotor.
    """
    given = list(require or [])
    split_requirements(given)  # malformed: exit 2 before any work
    design_obj = load_design(design)  # validates before the solver stack is imported
    from smqtool.report.documents.check_design import design_check_document
    from smqtool.report.robust import design_check_tables
    from smqtool.robust.design_check import check_design

    c = check_design(design_obj, uncertainty, faults)  # a bad --uncertainty or --faults: exit 2 before any work
    doc, failed = design_check_document(c, given)
    if c.uncertainty is not None and not json_out:
        err_console.print(f"uncertainty file: {safe(c.uncertainty.source)}", highlight=False)
    emit(doc, json_out, partial(design_check_tables, c))
    verdict(failed)
