"""``smqtool simulate``: fly a task in closed loop and write a report (HTML, metrics, time series)."""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from smqtool.cli._common import (
    EXIT_VERDICT,
    app,
    bad_option,
    check_output_folder,
    check_solver,
    console,
    err_console,
    safe,
)
from smqtool.design.schema import MAX_MAGNITUDE

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.simulation.result import Metrics, SimulationResult

PLANTS = ("rigid", "quadrotors", "mujoco")


def default_out_dir(design: str, task: str) -> Path:
    """``smqtool-out/<design>_<task>`` with anything but letters, digits, ``_.-`` replaced by ``_``."""
    return Path("smqtool-out") / re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{design}_{task}")


def write_outputs(res: SimulationResult, platform: Platform, out_dir: Path, with_sets: bool) -> dict[str, Path]:
    """Compute the feasible sets (when asked) and write the report files into ``out_dir``: all or none.

    Returns
    -------
    dict of str to Path
        ``{"metrics": ..., "timeseries": ..., "report": ...}``.
    """
    from smqtool._atomic import write_folder_atomic
    from smqtool.report.sim_report import FILES, simulation_files
    from smqtool.wrenchset.force_moment_sets import feasible_sets

    sets = feasible_sets(platform) if with_sets else None
    written = write_folder_atomic(out_dir, simulation_files(res, platform, sets))
    return {role: written[name] for role, name in FILES.items()}


@app.command("simulate")
def simulate_cmd(
    design: Annotated[str, typer.Argument(help="Design YAML file or bundled design name.")],
    task: Annotated[str, typer.Argument(help="Task YAML file or bundled task name (designs/tasks).")],
    scenario: Annotated[
        str | None,
        typer.Option(
            "--scenario",
            help="Scenario YAML file or bundled name (designs/scenarios): noise, delay, "
            "pushes, mismatch, gains, rates. Default: ideal, noise-free.",
        ),
    ] = None,
    gains: Annotated[
        Path | None, typer.Option("--gains", help="Gains YAML (k_x, k_r, k_v, eta); overrides the scenario's.")
    ] = None,
    plant: Annotated[
        str,
        typer.Option(
            "--plant",
            help="'rigid': reduced dynamics (4), exact thrust; 'quadrotors': + attitude dynamics (8), lag, stops; "
            "'mujoco': MuJoCo multibody model with joint-stop torques (pip install mujoco).",
        ),
    ] = "rigid",
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            help="Output folder for report.html, metrics.json, timeseries.csv (default: smqtool-out/<design>_<task>).",
        ),
    ] = None,
    duration: Annotated[
        float | None, typer.Option("--duration", help="Simulated time [s] (default: scenario's, else the task's).")
    ] = None,
    solver: Annotated[
        str, typer.Option("--solver", help="Allocation solver: auto, socp, barrier, dual, closed-form.")
    ] = "auto",
    json_out: Annotated[bool, typer.Option("--json", help="Print metrics.json to stdout.")] = False,
    no_sets: Annotated[
        bool, typer.Option("--no-sets", help="Skip the wrench-over-feasible-sets figure (saves ~1 s).")
    ] = False,
) -> None:
    """Closed-loop simulation with the S3Q/SmQ (Eq. (20)) or S2Q (Eq. (37)) controller; exit 1 if it diverges."""
    if plant not in PLANTS:
        raise bad_option("--plant", f"unknown plant {plant!r} (one of: {', '.join(PLANTS)})")
    if duration is not None and not 0 < duration <= MAX_MAGNITUDE:
        raise bad_option("--duration", f"must be in (0, {MAX_MAGNITUDE:g}] s, got {duration:g}")
    check_solver(solver)
    if out is not None:
        check_output_folder(out)
    from dataclasses import replace

    from smqtool.design.loader import load_design
    from smqtool.simulation.scenario_file import ScenarioSpec, load_gains, load_scenario
    from smqtool.trajectory.task import load_task

    d = load_design(design)
    tk = load_task(task)
    sc = load_scenario(scenario) if scenario is not None else ScenarioSpec()
    if gains is not None:
        sc = replace(sc, gains=load_gains(gains))
    if duration is not None:
        sc = replace(sc, duration=duration)
    from smqtool.simulation.runner import simulate

    out_dir = out or default_out_dir(d.platform.name, tk.name)
    check_output_folder(out_dir)
    with Progress(
        TextColumn("simulating"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"), TimeElapsedColumn(),
        console=err_console, transient=True, disable=json_out or not err_console.is_terminal,
    ) as prog:  # fmt: skip
        bar = prog.add_task("sim", total=1.0)
        res = simulate(d.platform, tk, sc, plant=plant, solver=solver, progress=lambda f: prog.update(bar, completed=f))
    paths = write_outputs(res, d.platform, out_dir, with_sets=not no_sets)
    m = res.metrics
    if json_out:
        sys.stdout.write(paths["metrics"].read_text(encoding="utf-8"))
    else:
        _render(m, paths["report"])
    if not m.completed:
        err_console.print(f"simulation did not complete: {safe(m.reason or str(m.status))}")
        raise typer.Exit(EXIT_VERDICT)


def _render(m: Metrics, report: Path) -> None:
    """The metrics table and the report's path, on stdout."""
    t = Table(
        title=f"{safe(m.design)} on {safe(m.task)} ({safe(m.scenario)}, {m.plant} plant)",
        title_justify="left",
    )
    t.add_column("metric")
    t.add_column("value", justify="right")
    t.add_row("status", safe(m.reason or str(m.status)))
    t.add_row("position error RMS / max \\[cm]", f"{100 * m.position_rms_m:.2f} / {100 * m.position_max_m:.2f}")
    t.add_row(
        f"attitude error RMS / max \\[deg] ({m.attitude_kind})",
        f"{m.attitude_rms_deg:.2f} / {m.attitude_max_deg:.2f}",
    )
    if m.roll_rms_deg is not None:
        t.add_row("roll about the bar RMS / max \\[deg]", f"{m.roll_rms_deg:.2f} / {m.roll_max_deg:.2f}")
    t.add_row("peak thrust use", ", ".join(f"{u:.0%}" for u in m.peak_thrust_use))
    t.add_row("peak tilt \\[deg]", ", ".join(f"{a:.1f}" for a in m.peak_tilt_deg))
    t.add_row(
        "infeasible / saturated control steps", f"{m.infeasible_steps} / {m.saturated_steps} of {m.control_steps}"
    )
    t.add_row("joint-stop steps", ", ".join(str(s) for s in m.joint_stop_steps))
    t.add_row("wall time \\[s] / real-time factor", f"{m.wall_time_s:.2f} / {m.real_time_factor:.1f}")
    console.print(t)
    console.print(f"report: {safe(str(report))}")
