"""``smqtool check-design``: is a design fully actuated, can it hover, what can it carry and push."""

from __future__ import annotations

from typing import Annotated

import typer

from smqtool.cli._common import EXIT_VERDICT, SmqCommand, app, bad_option, console, err_console, print_json, safe
from smqtool.cli._require import check_requirements, is_threshold, parse_requirement
from smqtool.design.loader import load_design

#: Names accepted by ``--require`` (kept here so that --help needs no solver import;
#: equal to :data:`smqtool.wrenchset.assessment.REQUIREMENTS`, checked by a test).
REQUIREMENTS = ("full-actuation", "hover")


@app.command("check-design", cls=SmqCommand)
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
            help="Exit 1 unless the design meets this requirement: 'full-actuation' (rank B = 6), "
            "'hover' (level hover feasible), or a threshold FIGURE<op>VALUE on any number of --json "
            "(op: >= <= > < ==; nested keys with dots), e.g. 'max_payload_kg>=1.5'. Repeatable.",
        ),
    ] = None,
) -> None:
    """Check a design: actuation, hover, capability figures.

    Mass properties, B(d) rank and actuation class, the hover allocation and the capability figures.
    """
    given = list(require or [])
    thresholds = [r for r in given if is_threshold(r)]
    named = [r for r in given if not is_threshold(r)]
    for r in named:
        if r not in REQUIREMENTS:
            raise bad_option(
                "--require",
                f"unknown requirement {r!r} (one of: {', '.join(REQUIREMENTS)}, or FIGURE<op>VALUE such as "
                "'max_payload_kg>=1.5')",
            )
    for r in thresholds:
        parse_requirement(r)  # a malformed threshold: exit 2 before any work
    design_obj = load_design(design)  # validates before the solver stack is imported
    from smqtool.wrenchset.assessment import assess_design

    rep = assess_design(design_obj)
    doc = rep.to_dict()
    failed_named = rep.failed_requirements(named)
    failed = [*failed_named, *check_requirements(doc, thresholds)]
    if json_out:
        verdicts = {r: r not in failed_named for r in named}
        verdicts |= {r: not check_requirements(doc, [r]) for r in thresholds}
        doc["requirements"] = {r: verdicts[r] for r in given}
        print_json(doc)
    else:
        from smqtool.report.design import design_tables

        for part in design_tables(rep):
            console.print(part)
    if failed:
        err_console.print(f"requirement not met: {safe('; '.join(failed))}", highlight=False)
        raise typer.Exit(EXIT_VERDICT)
