"""``smqtool run``: the main job in one command — check the design, certify the task, simulate it.

Composes the library calls of ``check-design`` (:func:`smqtool.wrenchset.assessment.assess_design`),
``certify-trajectory`` (:func:`smqtool.trajectory.certify.certify`) and ``simulate``
(:func:`smqtool.simulation.loop.runner.simulate`); the document is
:func:`smqtool.report.documents.run.run_document`; the inputs and the files are
:func:`smqtool.report.preflight.flight_inputs` and :func:`~smqtool.report.preflight.write_flight`.
"""

from __future__ import annotations

import sys
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from smqtool.cli._common import (
    DesignArg,
    DpiOpt,
    DurationOpt,
    GainsOpt,
    PlantOpt,
    ScenarioOpt,
    SmqCommand,
    SolverOpt,
    TaskArg,
    app,
    console,
    emit,
    fly,
    print_inputs,
    refuse_without_hover,
    require_option,
)
from smqtool.errors import ArgumentError
from smqtool.limits import DEFAULT_RATE
from smqtool.report.documents.requirements import parse_requirements

if TYPE_CHECKING:
    from collections.abc import Callable

OutOpt = Annotated[
    Path | None,
    typer.Option(
        "--out",
        help="Output folder (default: smqtool-out/run_<design>_<task>; with another plant than rigid, "
        "run-<plant>_<design>_<task>).",
    ),
]
RunRequireOpt = Annotated[list[str] | None, require_option("simulation.position_rms_m<=0.05")]
JsonOpt = Annotated[
    bool, typer.Option("--json", help="Print one JSON document: check_design, certification, simulation, report.")
]


@app.command("run", cls=SmqCommand)
def run_cmd(
    design: DesignArg,
    task: TaskArg,
    scenario: ScenarioOpt = None,
    gains: GainsOpt = None,
    plant: PlantOpt = "rigid",
    out: OutOpt = None,
    rate: Annotated[float, typer.Option("--rate", help="Certification sample rate [Hz].")] = DEFAULT_RATE,
    duration: DurationOpt = None,
    solver: SolverOpt = "auto",
    json_out: JsonOpt = False,
    dpi: DpiOpt = None,
    require: RunRequireOpt = None,
) -> None:
    """Check the design, certify the task, simulate it.

    The design must hover; the task must be certified; the run writes its report.
    Stops with exit code 1 at the first failed verdict (no hover at level attitude: one line,
    before any work; task not certified; simulation diverged or stopped); prints the report's
    path on success. The report holds all three steps' results.
    """
    if not 0 < rate < 1e6:  # NaN included; --duration is checked with the inputs (flight_inputs)
        raise ArgumentError("--rate", f"must be a finite number in (0, 1e6) Hz, got {rate:g}")
    thresholds = parse_requirements(require)  # malformed: exit 2 before any work
    from smqtool.report import preflight
    from smqtool.report.documents.run import run_document
    from smqtool.trajectory.certify import certify
    from smqtool.wrenchset.assessment import assess_design
    from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

    f = preflight.flight_inputs("run", design, task, scenario, gains, duration, plant, out)
    d, tk, p = f.design, f.task, f.design.platform
    refuse_without_hover(p)
    if not json_out:
        print_inputs(f.used)
    show: Callable[..., None] = console.print if not json_out else (lambda *a, **k: None)
    rep = assess_design(d)
    show(preflight.check_line(rep))
    if not rep.hover.feasible:
        emit(run_document(rep), json_out, ok=False, why="stopped: the design cannot hover", why_always=True)
    cert = certify(p, tk, rate=rate, solver=solver)
    show(preflight.certification_line(cert))
    if not cert.certified:
        why = "stopped: the task is not feasible as given (try certify-trajectory --time-scale)"
        emit(run_document(rep, tk, cert), json_out, ok=False, why=why, why_always=True)
    res = fly(d, tk, f.scenario, plant, solver, quiet=json_out)
    steps = preflight.preflight_sections(rep, cert)  # the report shows the first two steps before the flight
    prov, paths = preflight.write_flight(f, res, sys.argv, feasible_sets(p), steps, dpi)
    doc = run_document(rep, tk, cert, (res, prov, paths["report"]))
    m, lines = res.metrics, partial(preflight.flight_lines, res, paths["report"], step=True)
    why = f"simulation did not complete: {m.reason or str(m.status)}"
    emit(doc, json_out, lines, thresholds=thresholds, ok=m.completed, why=why, why_always=True)
