"""``smqtool check-design``: is a design fully actuated, can it hover, what can it carry and push."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from smqtool.cli._common import EXIT_VERDICT, SmqCommand, app, bad_option, console, err_console, print_json, safe
from smqtool.cli._require import check_requirements, is_threshold, parse_requirement
from smqtool.io.loader import load_design
from smqtool.registry import REQUIREMENTS  # noqa: E402  (names accepted by --require; no solver import)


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
    named, thresholds = _requirements(given)
    design_obj = load_design(design)  # validates before the solver stack is imported
    unc = _uncertainty(uncertainty, design_obj.platform, json_out)
    from smqtool.wrenchset.assessment import assess_design

    rep = assess_design(design_obj)
    doc = rep.to_dict()
    extra = _robust_parts(design_obj.platform, unc, faults if faults is not None else (unc.fault_count if unc else 0))
    for part in extra:
        doc |= part.to_json()
    failed_named = rep.failed_requirements(named)
    failed = [*failed_named, *check_requirements(doc, thresholds)]
    if json_out:
        verdicts = {r: r not in failed_named for r in named}
        verdicts |= {r: not check_requirements(doc, [r]) for r in thresholds}
        doc["requirements"] = {r: verdicts[r] for r in given}
        print_json(doc)
    else:
        from smqtool.report.design import design_tables

        for table in design_tables(rep):
            console.print(table)
        for part in extra:
            console.print(part.table(rep))
    if failed:
        err_console.print(f"requirement not met: {safe('; '.join(failed))}", highlight=False)
        raise typer.Exit(EXIT_VERDICT)


def _requirements(given: list[str]) -> tuple[list[str], list[str]]:
    """``(named, thresholds)`` of the --require values, refused (exit 2) before any work when malformed."""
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
        parse_requirement(r)
    return named, thresholds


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


class _Part:
    """A robust part of the report: its JSON keys and its table."""

    def __init__(self, obj: Any) -> None:
        self.obj = obj

    def to_json(self) -> dict[str, Any]:
        from smqtool.robust.faults import FaultAnalysis

        if isinstance(self.obj, FaultAnalysis):
            d = self.obj.to_dict()
            return {"faults": d["cases"], "fault_tolerant": d["fault_tolerant"], "faults_summary": d}
        return {"robust": self.obj.to_dict()}

    def table(self, rep: Any) -> Any:
        from smqtool.report.robust import fault_table, robust_table
        from smqtool.robust.faults import FaultAnalysis

        return fault_table(self.obj) if isinstance(self.obj, FaultAnalysis) else robust_table(rep, self.obj)


def _robust_parts(platform: Any, unc: Any, count: int) -> list[_Part]:
    """The worst-case figures (with an uncertainty file) and the failure cases (with a fault count)."""
    parts = []
    if unc is not None:
        from smqtool.robust.figures import robust_capability

        parts.append(_Part(robust_capability(platform, unc)))
    if count:
        from smqtool.robust.faults import analyse_faults

        if count >= platform.n:
            raise bad_option("--faults", f"{count} failures leave no quadrotor of the {platform.n} of {platform.name}")
        parts.append(_Part(analyse_faults(platform, count)))
    return parts
