"""``smqtool simulate DESIGN TASK --runs N``: a Monte Carlo campaign of closed-loop runs (docs/campaigns.md).

Thin: builds the campaign (:func:`smqtool.campaign.setup.build_campaign`, which checks the options), runs it
on the Dask backend (:func:`smqtool.campaign.run_campaign`), writes ``summary.json``, ``report.html``
and ``worst/`` (:func:`smqtool.report.campaign.write_campaign_outputs`) and prints the success rate.
Exit 0, or 1 when a ``--require`` threshold on ``summary.json`` is not met; 2 on bad input; 130 when
interrupted (the finished rows are kept in ``results.csv``; the same command resumes).
"""

from __future__ import annotations

from functools import partial
from pathlib import Path
from typing import Annotated

import typer

from smqtool.cli._common import (
    SCHEDULER_ENV,
    check_output_folder,
    emit,
    err_console,
    refuse_without_hover,
)
from smqtool.cli._interrupt import kept_interrupted
from smqtool.errors import ArgumentError
from smqtool.report.documents.requirements import parse_requirements

__all__ = ["RunsOpt", "SchedulerOpt", "SuccessOpt", "UncertaintyOpt", "WorkersOpt", "refuse_campaign_options",
           "run_campaign_cmd"]  # fmt: skip

RunsOpt = Annotated[
    int | None,
    typer.Option("--runs", help="A campaign of N runs (seeds base_seed + k, parameters drawn per run): "
                 "results.csv, summary.json, report.html (docs/campaigns.md)."),
]  # fmt: skip
UncertaintyOpt = Annotated[
    str | None,
    typer.Option("--uncertainty", help="With --runs: the uncertainty file the runs draw from (path or bundled name; "
                 "its optional campaign section: fault window, gusts)."),
]  # fmt: skip
WorkersOpt = Annotated[
    int | None,
    typer.Option("--workers", help="With --runs: Dask LocalCluster worker processes; 0: serial. Default: serial, "
                 "then one worker per core if the work left is worth the cluster's start-up."),
]  # fmt: skip
SchedulerOpt = Annotated[
    str | None,
    typer.Option("--scheduler", envvar=SCHEDULER_ENV, help="With --runs: an existing Dask scheduler (tcp://host:port)."),
]  # fmt: skip
SuccessOpt = Annotated[
    list[str] | None,
    typer.Option("--success", metavar="METRIC<op>VALUE", help="With --runs: a run succeeds when it completed and this "
                 "threshold on its metrics holds (repeatable). Default: completed and never infeasible."),
]  # fmt: skip


def refuse_campaign_options(**given: object) -> None:
    """Refuse a campaign option given without ``--runs`` (exit 2, one line naming it).

    A ``--scheduler`` whose value came from :data:`SCHEDULER_ENV` is allowed: it is not an option.
    """
    import os

    for name, value in given.items():
        if value is not None and not (name == "scheduler" and value == os.environ.get(SCHEDULER_ENV)):
            raise ArgumentError(f"--{name}", "only with --runs N (a campaign)")


def run_campaign_cmd(
    design: str,
    task: str,
    *,
    runs: int,
    scenario: str | None = None,
    uncertainty: str | None = None,
    plant: str = "rigid",
    solver: str = "auto",
    duration: float | None = None,
    gains: Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    out: Path | None = None,
    success: list[str] | None = None,
    require: list[str] | None = None,
    dpi: int | None = None,
    json_out: bool = False,
) -> None:
    """Run a campaign and write its outputs (module docstring); raises ``typer.Exit`` with the exit code."""
    from smqtool.campaign import parse_success, run_campaign
    from smqtool.campaign.resume import interrupted
    from smqtool.campaign.setup import build_campaign
    from smqtool.report import campaign as report
    from smqtool.report.console.progress import backend_bar
    from smqtool.report.preflight import default_out_dir

    thresholds = parse_requirements(require)
    criterion = parse_success(success)
    if out is not None:
        check_output_folder(out)
    spec = build_campaign(design, task, scenario, runs=runs, uncertainty=uncertainty, plant=plant, solver=solver,
                          duration=duration, gains=gains)  # fmt: skip
    refuse_without_hover(spec.platform)  # as a single run: exit 1 with one line, before any run
    out_dir = out or default_out_dir("campaign", plant, spec.platform.name, spec.task.spec.name)
    check_output_folder(out_dir)
    quiet = json_out or not err_console.is_terminal
    try:
        with backend_bar(workers, scheduler, "runs", runs, quiet) as (backend, progress):
            result = run_campaign(spec, out_dir, backend, criterion, progress)
        files = report.write_campaign_outputs(spec, result, out_dir, criterion, dpi)
    except KeyboardInterrupt:
        kept_interrupted(report.interrupted_message(interrupted(out_dir, runs)))
    inputs = {"design": spec.design_ref, "task": spec.task_ref, "scenario": spec.scenario_ref,
              "uncertainty": spec.uncertainty.source if spec.uncertainty else ""}  # fmt: skip
    lines = partial(report.campaign_lines, spec, result, backend.description, files | result.files)
    text = files["summary"].read_text(encoding="utf-8")
    emit(text, json_out, lines, inputs=inputs, thresholds=thresholds, highlight=False, soft_wrap=True)
