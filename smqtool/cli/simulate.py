"""``smqtool simulate``: fly a task in closed loop and write a report (HTML, metrics, time series)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from smqtool.cli._common import EXIT_VERDICT, app, bad_option, console, err_console, print_json

PLANTS = ("rigid", "quadrotors")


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
            help="'rigid': reduced dynamics (4) with the allocated thrust applied exactly; "
            "'quadrotors': adds attitude dynamics (8), low-level loop, thrust lag, joint stops.",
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
    if duration is not None and not duration > 0:
        raise bad_option("--duration", f"must be > 0, got {duration:g}")
    from dataclasses import replace

    from smqtool.design.loader import load_design
    from smqtool.design.scenario import ScenarioSpec, load_gains, load_scenario
    from smqtool.trajectory.task import load_task

    d = load_design(design)
    tk = load_task(task)
    sc = load_scenario(scenario) if scenario is not None else ScenarioSpec()
    if gains is not None:
        sc = replace(sc, gains=load_gains(gains))
    if duration is not None:
        sc = replace(sc, duration=duration)
    from smqtool.report.sim_report import write_simulation_outputs
    from smqtool.simulation.runner import simulate

    out_dir = out or Path("smqtool-out") / re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{d.platform.name}_{tk.name}")
    with Progress(
        TextColumn("simulating"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"), TimeElapsedColumn(),
        console=err_console, transient=True, disable=json_out,
    ) as prog:  # fmt: skip
        bar = prog.add_task("sim", total=1.0)
        res = simulate(d.platform, tk, sc, plant=plant, solver=solver, progress=lambda f: prog.update(bar, completed=f))
    paths = write_simulation_outputs(res, d.platform, out_dir, wrench_sets=not no_sets)
    m = res.metrics
    if json_out:
        print_json(m.to_dict())
    else:
        t = Table(
            title=f"{escape(m.design)} on {escape(m.task)} ({escape(m.scenario)}, {m.plant} plant)",
            title_justify="left",
        )
        t.add_column("metric")
        t.add_column("value", justify="right")
        t.add_row("status", escape(m.status))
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
        console.print(f"report: {escape(str(paths['report']))}")
    if m.status != "completed":
        err_console.print(f"simulation did not complete: {escape(m.status)}")
        raise typer.Exit(EXIT_VERDICT)
