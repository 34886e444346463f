"""``smqtool run``: the main job in one command — check the design, certify the task, simulate it."""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NoReturn

import typer

from smqtool.cli._common import (
    DPI_HELP,
    EXIT_VERDICT,
    SmqCommand,
    app,
    bad_option,
    check_output_folder,
    check_solver,
    console,
    err_console,
    parse_dpi,
    print_inputs,
    print_json,
    safe,
)
from smqtool.cli._require import check_requirements, parse_requirement
from smqtool.cli.simulate import PLANTS, default_out_dir, refuse_without_hover
from smqtool.io.schema import MAX_MAGNITUDE

if TYPE_CHECKING:
    from collections.abc import Callable

    from smqtool.io.loader import Design
    from smqtool.report.provenance import Provenance
    from smqtool.simulation.result import SimulationResult
    from smqtool.simulation.scenario.spec import ScenarioSpec
    from smqtool.trajectory.certify import Certification
    from smqtool.trajectory.tasks.task import Task
    from smqtool.wrenchset.assessment import DesignAssessment


def _check_options(plant: str, rate: float, duration: float | None, solver: str, out: Path | None) -> None:
    """Every option's value, before any work (exit 2 on the first bad one); spelled as ``simulate`` spells them."""
    if plant not in PLANTS:
        raise bad_option("--plant", f"unknown plant {plant!r} (one of: {', '.join(PLANTS)})")
    if not (rate > 0 and rate < 1e6):
        raise bad_option("--rate", f"must be a finite number in (0, 1e6) Hz, got {rate:g}")
    if duration is not None and not 0 < duration <= MAX_MAGNITUDE:
        raise bad_option("--duration", f"must be in (0, {MAX_MAGNITUDE:g}] s, got {duration:g}")
    check_solver(solver)
    if out is not None:
        check_output_folder(out)


def _inputs(
    design: str, task: str, scenario: str | None, gains: Path | None, duration: float | None
) -> tuple[Design, Task, ScenarioSpec, dict[str, Any]]:
    """Load the design, task and scenario (gains and duration applied); the files used, by role."""
    from smqtool.io.loader import load_design
    from smqtool.simulation.scenario.reader import ScenarioSpec, load_gains, load_scenario
    from smqtool.trajectory.tasks.task import load_task

    d = load_design(design)
    tk = load_task(task)
    sc = load_scenario(scenario) if scenario is not None else ScenarioSpec()
    used: dict[str, Any] = {"design": d.path, "task": tk.spec.source}
    if scenario is not None:
        used["scenario"] = sc.source
    if gains is not None:
        sc = replace(sc, gains=load_gains(gains))
        used["gains"] = gains
    if duration is not None:
        sc = replace(sc, duration=duration)
    return d, tk, sc, used


def _stop(doc: dict[str, Any], json_out: bool, why: str) -> NoReturn:
    """A step before the simulation failed: the JSON document so far (``--json``), the reason, exit 1."""
    if json_out:
        print_json(doc)
    err_console.print(f"stopped: {why}")
    raise typer.Exit(EXIT_VERDICT)


def _finish(doc: dict[str, Any], json_out: bool, thresholds: list[str], completed: bool) -> None:
    """Print the JSON document (``--json``), check ``--require`` and exit 1 on a failed verdict."""
    if json_out:
        print_json(doc)
    failed = check_requirements(doc, thresholds) if thresholds else []
    if failed:
        err_console.print(f"requirement not met: {safe('; '.join(failed))}", highlight=False)
    if failed or not completed:
        raise typer.Exit(EXIT_VERDICT)


DesignArg = Annotated[str, typer.Argument(help="Design YAML file or bundled design name.")]
TaskArg = Annotated[str, typer.Argument(help="Task YAML file or bundled task name (designs/tasks).")]
ScenarioOpt = Annotated[
    str | None, typer.Option("--scenario", help="Scenario for the simulation (file or bundled name).")
]
GainsOpt = Annotated[
    Path | None, typer.Option("--gains", help="Gains YAML (k_x, k_r, k_v, eta); overrides the scenario's.")
]
PlantOpt = Annotated[str, typer.Option("--plant", help="Simulation plant: rigid, quadrotors or mujoco.")]
OutOpt = Annotated[
    Path | None,
    typer.Option(
        "--out",
        help="Output folder (default: smqtool-out/run_<design>_<task>; with another plant than rigid, "
        "run-<plant>_<design>_<task>).",
    ),
]
RateOpt = Annotated[float, typer.Option("--rate", help="Certification sample rate [Hz].")]
DurationOpt = Annotated[
    float | None, typer.Option("--duration", help="Simulated time [s] (default: scenario's, else the task's).")
]
SolverOpt = Annotated[
    str,
    typer.Option(
        "--solver", help="Allocation solver (certification and simulation): auto, socp, barrier, dual, closed-form."
    ),
]
JsonOpt = Annotated[
    bool, typer.Option("--json", help="Print one JSON document: check_design, certification, simulation, report.")
]
DpiOpt = Annotated[str | None, typer.Option("--dpi", metavar="N", help=DPI_HELP)]
RequireOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--require",
        metavar="FIGURE<op>VALUE",
        help="Exit 1 unless this threshold on a figure of the --json document holds (op: >= <= > < ==), "
        "e.g. 'simulation.position_rms_m<=0.05'. Repeatable.",
    ),
]


@app.command("run", cls=SmqCommand)
def run_cmd(
    design: DesignArg,
    task: TaskArg,
    scenario: ScenarioOpt = None,
    gains: GainsOpt = None,
    plant: PlantOpt = "rigid",
    out: OutOpt = None,
    rate: RateOpt = 100.0,
    duration: DurationOpt = None,
    solver: SolverOpt = "auto",
    json_out: JsonOpt = False,
    dpi: DpiOpt = None,
    require: RequireOpt = None,
) -> None:
    """Check the design, certify the task, simulate it.

    The design must hover; the task must be certified; the run writes its report.
    Stops with exit code 1 at the first failed verdict (no hover at level attitude: one line,
    before any work; task not certified; simulation diverged or stopped); prints the report's
    path on success. The report holds all three steps' results.
    """
    _check_options(plant, rate, duration, solver, out)
    n_dpi = parse_dpi(dpi)
    thresholds = list(require or [])
    for r in thresholds:
        parse_requirement(r)  # malformed: exit 2 before any work
    d, tk, sc, used = _inputs(design, task, scenario, gains, duration)
    refuse_without_hover(d.platform)
    if not json_out:
        print_inputs(used)
    p = d.platform
    out_dir = out or default_out_dir("run", plant, p.name, tk.name)
    check_output_folder(out_dir)
    from smqtool.cli.certify import _cert_dict
    from smqtool.trajectory.certify import certify
    from smqtool.wrenchset.assessment import assess_design

    rep = assess_design(d)
    doc: dict[str, Any] = {"check_design": rep.to_dict(), "certification": None, "simulation": None, "report": None}
    show: Callable[..., None] = console.print if not json_out else (lambda *a, **k: None)
    _print_check(show, rep)
    if not rep.hover.feasible:
        _stop(doc, json_out, "the design cannot hover")
    cert = certify(p, tk, rate=rate, solver=solver)
    doc["certification"] = {"task": tk.name, "task_file": tk.spec.source} | _cert_dict(cert, p)
    _print_cert(show, cert)
    if not cert.certified:
        _stop(doc, json_out, "the task is not feasible as given (try certify-trajectory --time-scale)")
    from smqtool.report.provenance import collect_provenance
    from smqtool.report.simulation.outputs import metrics_doc
    from smqtool.report.simulation.tables import metrics_table, outcome_markup
    from smqtool.simulation.loop.runner import simulate

    res = simulate(p, tk, sc, plant=plant, solver=solver)
    prov = collect_provenance(used, sys.argv)
    report = _write(res, d, rep, cert, prov, out_dir, n_dpi)
    m = res.metrics
    doc["simulation"] = metrics_doc(m, prov, res.compile_time_s)
    doc["report"] = str(report)
    show(
        f"[bold]3. simulate[/bold] ({safe(m.scenario)}, {safe(m.plant)} plant): "
        f"{outcome_markup(m, res.quadrotor_names)}"
    )
    for table in metrics_table(m, res.quadrotor_names, res.compile_time_s):
        show(table)
    show(f"report: {safe(str(report))}")
    if not m.completed:
        err_console.print(f"simulation did not complete: {safe(m.reason or str(m.status))}")
    _finish(doc, json_out, thresholds, completed=m.completed)


def _print_check(show: Callable[..., None], rep: DesignAssessment) -> None:
    from smqtool.report.simulation.tables import sig

    a, c, p = rep.actuation, rep.capability, rep.platform
    show(
        f"[bold]1. check-design[/bold] {safe(p.name)}: {safe(a.actuation_class)}, hover "
        f"{'feasible' if rep.hover.feasible else 'INFEASIBLE'}, payload {sig(c.max_payload_kg)} kg, "
        + (f"lateral force {sig(c.lateral_min_N)} N, " if c.lateral_min_N is not None else "")
        + f"hover margin {sig(c.margin.value)} N"
    )


def _print_cert(show: Callable[..., None], cert: Certification) -> None:
    from smqtool.report.simulation.tables import sig

    w = cert.worst
    show(
        f"[bold]2. certify-trajectory[/bold] {safe(cert.task)}: "
        f"{'CERTIFIED' if cert.certified else 'NOT CERTIFIED'} ({cert.t.size} samples, "
        f"{cert.n_infeasible} infeasible; worst at t = {sig(w.time)} s, {safe(str(w.quadrotor))} {safe(w.limit)})"
    )


def _write(
    res: SimulationResult,
    d: Design,
    rep: DesignAssessment,
    cert: Certification,
    prov: Provenance,
    out_dir: Path,
    dpi: int | None,
) -> Path:
    """The report files (with the check-design and certification results and the provenance), all or none."""
    from smqtool._atomic import write_folder_atomic
    from smqtool.report.preflight import preflight_sections
    from smqtool.report.simulation.outputs import FILES, simulation_files
    from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

    files = simulation_files(res, d.platform, feasible_sets(d.platform), provenance=prov,
                             preflight=preflight_sections(rep, cert), dpi=dpi)  # fmt: skip
    return write_folder_atomic(out_dir, files)[FILES["report"]]
