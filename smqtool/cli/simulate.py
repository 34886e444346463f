"""``smqtool simulate``: fly a task in closed loop and write a report (HTML, metrics, time series)."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from smqtool.cli._common import (
    EXIT_VERDICT,
    DpiOpt,
    RequireOpt,
    SmqCommand,
    app,
    bad_option,
    check_output_folder,
    check_solver,
    console,
    err_console,
    parse_dpi,
    print_inputs,
    safe,
)
from smqtool.cli._require import check_requirements, parse_requirements
from smqtool.io.schema import MAX_MAGNITUDE

if TYPE_CHECKING:
    from collections.abc import Mapping

    from smqtool.io.loader import Design
    from smqtool.model.platform import Platform
    from smqtool.simulation.result import Metrics, SimulationResult
    from smqtool.simulation.scenario.spec import ScenarioSpec
    from smqtool.trajectory.tasks.task import Task

PLANTS = ("rigid", "quadrotors", "mujoco")


#: The default ``--out`` folder, named by command and plant so that ``run`` and ``simulate`` (or two
#: plants) never overwrite each other's output: ``smqtool-out/run_<design>_<task>``,
#: ``smqtool-out/simulate_<design>_<task>``, ``smqtool-out/simulate-mujoco_<design>_<task>``.
DEFAULT_OUT = "smqtool-out/<command>[-<plant>]_<design>_<task>"


def default_out_dir(command: str, plant: str, design: str, task: str) -> Path:
    """``smqtool-out/<command>[-<plant>]_<design>_<task>`` (no plant part for the default ``rigid``).

    Anything but letters, digits and ``_.-`` in the name is replaced by ``_``.
    """
    head = command if plant == "rigid" else f"{command}-{plant}"
    return Path("smqtool-out") / re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{head}_{design}_{task}")


def write_outputs(
    res: SimulationResult,
    platform: Platform,
    out_dir: Path,
    with_sets: bool,
    dpi: int | None = None,
    inputs: Mapping[str, object] | None = None,
) -> dict[str, Path]:
    """Compute the feasible sets (when asked) and write the report files into ``out_dir``: all or none.

    ``dpi`` is the raster resolution of the report's figures (default: each figure's own).

    Returns
    -------
    dict of str to Path
        ``{"metrics": ..., "timeseries": ..., "report": ...}``.
    """
    from smqtool._atomic import write_folder_atomic
    from smqtool.report.provenance import collect_provenance
    from smqtool.report.simulation.outputs import FILES, simulation_files
    from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

    sets = feasible_sets(platform) if with_sets else None
    prov = collect_provenance(inputs, sys.argv) if inputs is not None else None  # input files: version, hashes
    files = simulation_files(res, platform, sets, provenance=prov, dpi=dpi)
    written = write_folder_atomic(out_dir, files)
    return {role: written[name] for role, name in FILES.items()}


ScenarioOpt = Annotated[
    str | None,
    typer.Option(
        "--scenario",
        help="Scenario YAML file or bundled name (designs/scenarios): noise, delay, "
        "pushes, mismatch, gains, rates. Default: ideal, noise-free.",
    ),
]
GainsOpt = Annotated[
    Path | None, typer.Option("--gains", help="Gains YAML (k_x, k_r, k_v, eta); overrides the scenario's.")
]
PlantOpt = Annotated[
    str,
    typer.Option(
        "--plant",
        help="'rigid': reduced dynamics (4), exact thrust; 'quadrotors': + attitude dynamics (8), lag, stops; "
        "'mujoco': MuJoCo multibody model with joint-stop torques (pip install mujoco).",
    ),
]
OutOpt = Annotated[
    Path | None,
    typer.Option(
        "--out",
        help="Output folder for report.html, metrics.json, timeseries.csv (default: smqtool-out/simulate_<design>_"
        "<task>; with another plant than rigid, simulate-<plant>_<design>_<task>).",
    ),
]
DurationOpt = Annotated[
    float | None, typer.Option("--duration", help="Simulated time [s] (default: scenario's, else the task's).")
]


def refuse_without_hover(platform: Platform) -> None:
    """Exit 1 with one line when the design cannot hover at level attitude (``simulate`` and ``run``, before any work).

    The fast allocator decides the hover wrench G (``allocate(platform, platform.G())``, with its
    SOCP hand-over near the boundary); its status and reason are the line. A hover that no solver
    could decide is "could not decide" (exit 3).

    Raises
    ------
    typer.Exit
        Code 1 after ``cannot hover at level attitude: ...`` on stderr.
    UndecidedError
        When the allocation is undecided.
    """
    import numpy as np

    from smqtool.allocation import allocate
    from smqtool.allocation.result import AllocationStatus
    from smqtool.errors import UndecidedError

    res = allocate(platform, platform.G())
    if res.feasible:
        return
    if res.status is AllocationStatus.UNDECIDED:
        raise UndecidedError(f"hover allocation of {platform.name}: {res.status_text}")
    weight = float(np.linalg.norm(platform.G()[:3]))
    err_console.print(
        safe(
            f"cannot hover at level attitude: {platform.name}'s hover wrench G (weight {weight:.4g} N) is outside "
            f"its feasible set; {res.solver}: {res.status_text}"
        ),
        soft_wrap=True,
        highlight=False,
    )
    raise typer.Exit(EXIT_VERDICT)


def _load(
    design: str, task: str, scenario: str | None, gains: Path | None, duration: float | None
) -> tuple[Design, Task, ScenarioSpec]:
    """The design, the task and the scenario (with ``--gains`` and ``--duration`` applied)."""
    from dataclasses import replace

    from smqtool.io.loader import load_design
    from smqtool.simulation.scenario.reader import ScenarioSpec, load_gains, load_scenario
    from smqtool.trajectory.tasks.task import load_task

    d = load_design(design)
    tk = load_task(task)
    sc = load_scenario(scenario) if scenario is not None else ScenarioSpec()
    if gains is not None:
        sc = replace(sc, gains=load_gains(gains))
    if duration is not None:
        sc = replace(sc, duration=duration)
    return d, tk, sc


@app.command("simulate", cls=SmqCommand)
def simulate_cmd(
    design: Annotated[str, typer.Argument(help="Design YAML file or bundled design name.")],
    task: Annotated[str, typer.Argument(help="Task YAML file or bundled task name (designs/tasks).")],
    scenario: ScenarioOpt = None,
    gains: GainsOpt = None,
    plant: PlantOpt = "rigid",
    out: OutOpt = None,
    duration: DurationOpt = None,
    solver: Annotated[
        str, typer.Option("--solver", help="Allocation solver: auto, socp, barrier, dual, closed-form.")
    ] = "auto",
    json_out: Annotated[bool, typer.Option("--json", help="Print metrics.json to stdout.")] = False,
    no_sets: Annotated[
        bool, typer.Option("--no-sets", help="Skip the wrench-over-feasible-sets figure (saves ~1 s).")
    ] = False,
    dpi: DpiOpt = None,
    require: RequireOpt = None,
) -> None:
    """Fly a task in closed loop and write its report.

    The S3Q/SmQ controller, Eq. (20), or the S2Q one, Eq. (37); exit 1 if the run diverges.
    """
    if plant not in PLANTS:
        raise bad_option("--plant", f"unknown plant {plant!r} (one of: {', '.join(PLANTS)})")
    if duration is not None and not 0 < duration <= MAX_MAGNITUDE:
        raise bad_option("--duration", f"must be in (0, {MAX_MAGNITUDE:g}] s, got {duration:g}")
    check_solver(solver)
    n_dpi = parse_dpi(dpi)
    thresholds = parse_requirements(require)  # a malformed one: exit 2 before any work
    if out is not None:
        check_output_folder(out)
    d, tk, sc = _load(design, task, scenario, gains, duration)
    refuse_without_hover(d.platform)
    from smqtool.simulation.loop.runner import simulate

    out_dir = out or default_out_dir("simulate", plant, d.platform.name, tk.name)
    check_output_folder(out_dir)
    with Progress(
        TextColumn("simulating"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"), TimeElapsedColumn(),
        console=err_console, transient=True, disable=json_out or not err_console.is_terminal,
    ) as prog:  # fmt: skip
        bar = prog.add_task("sim", total=1.0)
        res = simulate(d.platform, tk, sc, plant=plant, solver=solver, progress=lambda f: prog.update(bar, completed=f))
    files_used = {"design": d.path, "task": tk.spec.source, "scenario": sc.source, "gains": gains}
    paths = write_outputs(res, d.platform, out_dir, with_sets=not no_sets, dpi=n_dpi, inputs=files_used)
    m = res.metrics
    failed = check_requirements(json.loads(paths["metrics"].read_text(encoding="utf-8")), thresholds)
    if json_out:
        sys.stdout.write(paths["metrics"].read_text(encoding="utf-8"))
    else:
        print_inputs({role: f for role, f in files_used.items() if f})  # no scenario: source ""
        _render(m, paths["report"], res.quadrotor_names, res.compile_time_s)
    if not m.completed:
        err_console.print(f"simulation did not complete: {safe(m.reason or str(m.status))}")
    if failed:
        err_console.print(f"requirement not met: {safe('; '.join(failed))}", highlight=False)
    if failed or not m.completed:
        raise typer.Exit(EXIT_VERDICT)


def _render(m: Metrics, report: Path, names: tuple[str, ...] | None = None, compile_s: float = 0.0) -> None:
    """The metrics tables (units, 3-4 significant digits, the outcome in colour; compile time apart), the report."""
    from smqtool.report.simulation.tables import metrics_table

    for table in metrics_table(m, names, compile_s):
        console.print(table)
    console.print(f"report: {safe(str(report))}")
