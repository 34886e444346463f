"""``smqtool simulate``: fly a task in closed loop and write a report (HTML, metrics, time series).

Calls :func:`smqtool.simulation.loop.runner.simulate` on the inputs of
:func:`smqtool.report.preflight.flight_inputs`; the files are
:func:`smqtool.report.preflight.write_flight`, the lines
:func:`smqtool.report.preflight.flight_lines`. With ``--runs N``: a campaign (:mod:`smqtool.cli._campaign`).
"""

from __future__ import annotations

import sys
from functools import partial
from pathlib import Path
from typing import Annotated

import typer

from smqtool.cli import _campaign as campaign_cli  # simulate --runs N (not a command: it registers none)
from smqtool.cli._common import (
    DesignArg,
    DpiOpt,
    DurationOpt,
    GainsOpt,
    PlantOpt,
    RequireOpt,
    ScenarioOpt,
    SmqCommand,
    SolverOpt,
    TaskArg,
    app,
    emit,
    fly,
    refuse_without_hover,
)
from smqtool.report.documents.requirements import parse_requirements
from smqtool.report.preflight import default_out_dir

__all__ = ["default_out_dir", "simulate_cmd"]

OutOpt = Annotated[
    Path | None,
    typer.Option(
        "--out",
        help="Output folder for report.html, metrics.json, timeseries.csv (default: smqtool-out/simulate_<design>_"
        "<task>; with another plant than rigid, simulate-<plant>_<design>_<task>).",
    ),
]


@app.command("simulate", cls=SmqCommand)
def simulate_cmd(
    design: DesignArg,
    task: TaskArg,
    scenario: ScenarioOpt = None,
    gains: GainsOpt = None,
    plant: PlantOpt = "rigid",
    out: OutOpt = None,
    duration: DurationOpt = None,
    solver: SolverOpt = "auto",
    json_out: Annotated[bool, typer.Option("--json", help="Print metrics.json to stdout.")] = False,
    no_sets: Annotated[
        bool, typer.Option("--no-sets", help="Skip the wrench-over-feasible-sets figure (saves ~1 s).")
    ] = False,
    dpi: DpiOpt = None,
    require: RequireOpt = None,
    runs: campaign_cli.RunsOpt = None,
    uncertainty: campaign_cli.UncertaintyOpt = None,
    workers: campaign_cli.WorkersOpt = None,
    scheduler: campaign_cli.SchedulerOpt = None,
    success: campaign_cli.SuccessOpt = None,
) -> None:
    """Fly a task in closed loop and write its report.

    The S3Q/SmQ controller, Eq. (20), or the S2Q one, Eq. (37); exit 1 if the run diverges.
    With --runs N: a Monte Carlo campaign of N runs on the Dask backend (docs/campaigns.md).
    """
    if runs is not None:  # a campaign: smqtool/cli/_campaign.py
        campaign_cli.run_campaign_cmd(design, task, runs=runs, scenario=scenario, uncertainty=uncertainty, plant=plant,
                                      solver=solver, duration=duration, gains=gains, workers=workers,
                                      scheduler=scheduler, out=out, success=success, require=require, dpi=dpi,
                                      json_out=json_out)  # fmt: skip
        return
    campaign_cli.refuse_campaign_options(uncertainty=uncertainty, workers=workers, scheduler=scheduler, success=success)
    thresholds = parse_requirements(require)  # a malformed one: exit 2 before any work
    from smqtool.report.preflight import flight_inputs, flight_lines, write_flight
    from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

    f = flight_inputs("simulate", design, task, scenario, gains, duration, plant, out)
    refuse_without_hover(f.design.platform)
    res = fly(f.design, f.task, f.scenario, plant, solver, quiet=json_out)
    sets = None if no_sets else feasible_sets(f.design.platform)
    _, paths = write_flight(f, res, sys.argv, sets, dpi=dpi)  # the input files' provenance: version, hashes
    m, lines = res.metrics, partial(flight_lines, res, paths["report"])
    why = f"simulation did not complete: {m.reason or str(m.status)}"
    text = paths["metrics"].read_text(encoding="utf-8")
    emit(text, json_out, lines, inputs=f.used, thresholds=thresholds, ok=m.completed, why=why, why_always=True)
