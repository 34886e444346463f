"""``smqtool check-design``: is a design fully actuated, can it hover, what can it carry and push."""

from __future__ import annotations

from typing import Annotated

import typer

from smqtool.cli._common import EXIT_VERDICT, app, bad_option, console, err_console, print_json
from smqtool.design.loader import load_design

#: Names accepted by ``--require`` (kept here so that --help needs no solver import;
#: equal to :data:`smqtool.wrenchset.assessment.REQUIREMENTS`, checked by a test).
REQUIREMENTS = ("full-actuation", "hover")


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
    from smqtool.wrenchset.assessment import assess_design

    rep = assess_design(design_obj)
    failed = rep.failed_requirements(required)
    if json_out:
        doc = rep.to_dict()
        doc["requirements"] = {r: r not in failed for r in required}
        print_json(doc)
    else:
        from smqtool.report.design import design_tables

        for part in design_tables(rep):
            console.print(part)
    if failed:
        err_console.print(f"requirement not met: {', '.join(failed)}")
        raise typer.Exit(EXIT_VERDICT)
