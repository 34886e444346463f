"""``smqtool check-design``: is a design fully actuated, can it hover, what can it carry and push.

Calls :func:`smqtool.wrenchset.assessment.assess_design` (``--uncertainty``:
:func:`smqtool.robust.figures.robust_capability`, ``--faults``: :func:`smqtool.robust.faults.analyse_faults`);
the document is :func:`smqtool.report.documents.check_design.check_design_document`, the tables
:func:`smqtool.report.design.design_tables` (and :mod:`smqtool.report.robust`'s).
"""

from __future__ import annotations

from typing import Annotated, Any

import typer

from smqtool.cli._common import DesignArg, SmqCommand, app, bad_option, console, err_console, print_json, safe, verdict
from smqtool.io.loader import load_design
from smqtool.report.documents.requirements import (
    check_requirements,
    requirement_verdicts,
    split_requirements,
)


@app.command("check-design", cls=SmqCommand)
def check_design_cmd(
    design: DesignArg,
    json_out: Annotated[
        bool, typer.Option("--json", help="Print the report as JSON (stable keys, see README).")
    ] = False,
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
    from smqtool.report.documents.check_design import check_design_document

    given = list(require or [])
    named, thresholds = split_requirements(given)  # malformed: exit 2 before any work
    design_obj = load_design(design)  # validates before the solver stack is imported
    platform = design_obj.platform
    unc = _uncertainty(uncertainty, platform, json_out)
    count = faults if faults is not None else (unc.fault_count if unc else 0)
    if count >= platform.n:
        raise bad_option("--faults", f"{count} failures leave no quadrotor of the {platform.n} of {platform.name}")
    from smqtool.robust.worst_cases import worst_cases
    from smqtool.wrenchset.assessment import assess_design

    rep = assess_design(design_obj)
    robust, fa = worst_cases(platform, unc, count)
    doc = check_design_document(rep, robust, fa)
    failed_named = rep.failed_requirements(named)
    failed = [*failed_named, *check_requirements(doc, thresholds)]
    if json_out:
        doc["requirements"] = requirement_verdicts(doc, given, failed_named)
        print_json(doc)
    else:
        from smqtool.report.design import design_tables
        from smqtool.report.robust import fault_table, robust_table

        extra = ([robust_table(rep, robust)] if robust is not None else []) + (
            [fault_table(fa)] if fa is not None else []
        )
        for table in design_tables(rep) + extra:
            console.print(table)
    verdict(failed)


def _uncertainty(name: str | None, platform: Any, json_out: bool) -> Any:
    """The uncertainty file given (checked against the design: exit 2 naming its field), or None."""
    if name is None:
        return None
    from smqtool.robust.uncertainty_file import check_against, load_uncertainty

    unc = load_uncertainty(name)
    check_against(unc, platform)
    if not json_out:
        err_console.print(f"uncertainty file: {safe(unc.source)}", highlight=False)
    return unc
