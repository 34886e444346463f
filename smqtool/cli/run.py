"""``smqtool run``: the main job in one command — check the design, certify the task, simulate it."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Annotated

import typer

from smqtool.cli._common import EXIT_VERDICT, app, bad_option, check_output_folder, console, err_console, safe
from smqtool.cli.simulate import PLANTS, default_out_dir, write_outputs


@app.command("run")
def run_cmd(
    design: Annotated[str, typer.Argument(help="Design YAML file or bundled design name.")],
    task: Annotated[str, typer.Argument(help="Task YAML file or bundled task name (designs/tasks).")],
    scenario: Annotated[
        str | None, typer.Option("--scenario", help="Scenario for the simulation (file or bundled name).")
    ] = None,
    plant: Annotated[str, typer.Option("--plant", help="Simulation plant: rigid, quadrotors or mujoco.")] = "rigid",
    out: Annotated[
        Path | None, typer.Option("--out", help="Output folder (default: smqtool-out/<design>_<task>).")
    ] = None,
    rate: Annotated[float, typer.Option("--rate", help="Certification sample rate [Hz].")] = 100.0,
) -> None:
    """Check the design (hover must be feasible), certify the task, simulate it and write the report.

    Stops with exit code 1 at the first failed verdict (no hover, task not certified,
    simulation diverged); prints the report's path on success.
    """
    if plant not in PLANTS:
        raise bad_option("--plant", f"unknown plant {plant!r} (one of: {', '.join(PLANTS)})")
    if not (rate > 0 and rate < 1e6):
        raise bad_option("--rate", f"must be a finite number in (0, 1e6) Hz, got {rate:g}")
    if out is not None:
        check_output_folder(out)
    from smqtool.design.loader import load_design
    from smqtool.simulation.runner import simulate
    from smqtool.simulation.scenario_file import ScenarioSpec, load_scenario
    from smqtool.trajectory.certify import certify
    from smqtool.trajectory.task import load_task
    from smqtool.wrenchset.assessment import assess_design

    d = load_design(design)
    tk = load_task(task)
    sc = load_scenario(scenario) if scenario is not None else ScenarioSpec()
    p = d.platform
    out_dir = out or default_out_dir(p.name, tk.name)
    check_output_folder(out_dir)
    rep = assess_design(d)
    a, c = rep.actuation, rep.capability
    console.print(
        f"[bold]1. check-design[/bold] {safe(p.name)}: {safe(a.actuation_class)}, hover "
        f"{'feasible' if rep.hover.feasible else 'INFEASIBLE'}, payload {c.max_payload_kg:.2f} kg, "
        + (f"lateral force {c.lateral_min_N:.1f} N, " if c.lateral_min_N is not None else "")
        + f"hover margin {c.margin.value:.2f} N"
    )
    if not rep.hover.feasible:
        err_console.print("stopped: the design cannot hover")
        raise typer.Exit(EXIT_VERDICT)
    cert = certify(p, tk, rate=rate)
    w = cert.worst
    console.print(
        f"[bold]2. certify-trajectory[/bold] {safe(tk.name)}: "
        f"{'CERTIFIED' if cert.certified else 'NOT CERTIFIED'} ({cert.t.size} samples, "
        f"{cert.n_infeasible} infeasible; worst at t = {w.time:.2f} s, {safe(str(w.quadrotor))} {safe(w.limit)})"
    )
    if not cert.certified:
        err_console.print("stopped: the task is not feasible as given (try certify-trajectory --time-scale)")
        raise typer.Exit(EXIT_VERDICT)
    res = simulate(p, tk, replace(sc), plant=plant)
    m = res.metrics
    paths = write_outputs(res, p, out_dir, with_sets=True)
    console.print(
        f"[bold]3. simulate[/bold] ({safe(m.scenario)}, {m.plant} plant): {safe(m.reason or str(m.status))}; "
        f"position RMS "
        f"{100 * m.position_rms_m:.2f} cm, attitude RMS {m.attitude_rms_deg:.2f} deg, real-time factor "
        f"{m.real_time_factor:.1f}"
    )
    console.print(f"report: {safe(str(paths['report']))}")
    if not m.completed:
        raise typer.Exit(EXIT_VERDICT)
