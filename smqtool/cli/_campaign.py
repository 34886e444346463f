"""``smqtool simulate DESIGN TASK --runs N``: a Monte Carlo campaign of closed-loop runs (docs/campaigns.md).

Thin: builds the campaign (:func:`smqtool.campaign.setup.build_campaign`, which checks the options), runs it
on the Dask backend (:func:`smqtool.campaign.run_campaign`), writes ``summary.json``, ``report.html``
and ``worst/`` (:func:`smqtool.report.campaign.write_campaign_outputs`) and prints the success rate.
Exit 0, or 1 when a ``--require`` threshold on ``summary.json`` is not met; 2 on bad input; 130 when
interrupted (the finished rows are kept in ``results.csv``; the same command resumes).
Also the Dask progress bar that ``design sweep`` shares (:func:`backend_progress`).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from smqtool.cli._common import (
    bad_option,
    check_output_folder,
    console,
    err_console,
    print_inputs,
    refuse_without_hover,
    verdict,
)
from smqtool.cli._interrupt import kept_interrupted
from smqtool.report.documents.requirements import check_requirements, parse_requirements

if TYPE_CHECKING:
    from smqtool.parallel import Backend

__all__ = [
    "RunsOpt",
    "SchedulerOpt",
    "SuccessOpt",
    "UncertaintyOpt",
    "WorkersOpt",
    "backend_progress",
    "refuse_campaign_options",
    "run_campaign_cmd",
]

#: Environment variable naming a Dask scheduler (``--scheduler`` of campaigns and ``design sweep|optimize``).
SCHEDULER_ENV = "SMQTOOL_DASK_SCHEDULER"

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
            raise bad_option(f"--{name}", "only with --runs N (a campaign)")


@contextmanager
def backend_progress(
    workers: int | None, scheduler: str | None, what: str, total: int | None, quiet: bool = False
) -> Iterator[tuple[Backend, Callable[[int, int], None]]]:
    """The Dask backend (:func:`smqtool.parallel.open_backend`) and a progress bar of ``what`` on stderr.

    Yields the backend and ``progress(done, total)``, the library's progress callback; ``quiet`` hides the bar.
    """
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from smqtool.parallel import open_backend

    columns = (TextColumn("{task.description}"), BarColumn(bar_width=20), MofNCompleteColumn(),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())  # fmt: skip
    with open_backend(workers, scheduler) as backend, Progress(*columns, console=err_console, disable=quiet) as bar:
        task = bar.add_task(f"{what} ({backend.label})", total=total)

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total, description=f"{what} ({backend.label})")

        yield backend, progress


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
        with backend_progress(workers, scheduler, "runs", runs, quiet) as (backend, progress):
            result = run_campaign(spec, out_dir, backend, criterion, progress)
        files = report.write_campaign_outputs(spec, result, out_dir, criterion, dpi)
    except KeyboardInterrupt:
        kept_interrupted(report.interrupted_message(interrupted(out_dir, runs)))
    text = files["summary"].read_text(encoding="utf-8")
    failed = check_requirements(json.loads(text), thresholds)
    if json_out:
        sys.stdout.write(text)
    else:
        print_inputs({"design": spec.design_ref, "task": spec.task_ref, "scenario": spec.scenario_ref,
                      "uncertainty": spec.uncertainty.source if spec.uncertainty else ""})  # fmt: skip
        for line in report.campaign_lines(spec, result, backend.description, files | result.files):
            console.print(line, highlight=False, soft_wrap=True)
    verdict(failed)
