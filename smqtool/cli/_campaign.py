"""``smqtool simulate DESIGN TASK --runs N``: a Monte Carlo campaign of closed-loop runs (docs/campaigns.md).

Thin: checks the options, builds the campaign (:func:`smqtool.campaign.setup.build_campaign`), runs it
on the Dask backend (:func:`smqtool.campaign.run_campaign`), writes ``summary.json``, ``report.html``
and ``worst/`` (:func:`smqtool.report.campaign.write_campaign_outputs`) and prints the success rate.
Exit 0, or 1 when a ``--require`` threshold on ``summary.json`` is not met; 2 on bad input; 130 when
interrupted (the finished rows are kept in ``results.csv``; the same command resumes).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, NoReturn

import typer
from rich.markup import escape

from smqtool.cli._common import (
    EXIT_INTERRUPTED,
    EXIT_VERDICT,
    SOLVER_CHOICES,
    bad_option,
    check_output_folder,
    console,
    err_console,
    print_inputs,
    refuse_without_hover,
    safe,
)
from smqtool.cli._interrupt import Interrupt
from smqtool.errors import SmqError
from smqtool.io.schema import MAX_MAGNITUDE
from smqtool.report.documents.requirements import check_requirements, parse_requirements

if TYPE_CHECKING:
    from smqtool.campaign.result import CampaignResult
    from smqtool.campaign.spec import CampaignSpec

__all__ = [
    "PLANTS",
    "RunsOpt",
    "SchedulerOpt",
    "SuccessOpt",
    "UncertaintyOpt",
    "WorkersOpt",
    "default_campaign_out",
    "refuse_campaign_options",
    "run_campaign_cmd",
]

PLANTS = ("rigid", "quadrotors", "mujoco")
#: Environment variable naming a Dask scheduler (as ``design sweep``'s).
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
    """Refuse a campaign option given without ``--runs`` (exit 2, one line naming it)."""
    for name, value in given.items():
        if value is not None and not (name == "scheduler" and _from_env(value)):
            raise bad_option(f"--{name}", "only with --runs N (a campaign)")


def _from_env(value: object) -> bool:
    """Whether ``--scheduler``'s value came from the environment (allowed without --runs: it is not an option)."""
    import os

    return value == os.environ.get(SCHEDULER_ENV)


def default_campaign_out(plant: str, design: str, task: str) -> Path:
    """``smqtool-out/campaign[-<plant>]_<design>_<task>`` (no plant part for ``rigid``)."""
    head = "campaign" if plant == "rigid" else f"campaign-{plant}"
    return Path("smqtool-out") / re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{head}_{design}_{task}")


def _check_options(runs: int, plant: str, workers: int | None, duration: float | None, solver: str) -> None:
    from smqtool.campaign.spec import MAX_RUNS

    if not 1 <= runs <= MAX_RUNS:
        raise bad_option("--runs", f"must be in [1, {MAX_RUNS:,}], got {runs}")
    if plant not in PLANTS:
        raise bad_option("--plant", f"unknown plant {plant!r} (one of: {', '.join(PLANTS)})")
    if workers is not None and workers < 0:
        raise bad_option("--workers", f"must be >= 0 (0: serial, in this process), got {workers}")
    if duration is not None and not 0 < duration <= MAX_MAGNITUDE:
        raise bad_option("--duration", f"must be in (0, {MAX_MAGNITUDE:g}] s, got {duration:g}")
    if solver not in SOLVER_CHOICES:
        raise bad_option("--solver", f"unknown solver {solver!r} (one of: {', '.join(SOLVER_CHOICES)})")


def _interrupted(out: Path, total: int) -> NoReturn:
    """Exit 130 saying which rows are kept (the boundary's "no partial output" is not true here)."""
    from smqtool.io.sweep_table import read_table
    from smqtool.report.campaign import discard_derived

    Interrupt.hit = Interrupt.reported = True
    gone = discard_derived(out)
    path = out / "results.csv"
    try:
        kept = len({r[0] for r in read_table(path)[1] if r[0].isdigit() and int(r[0]) < total}) if path.exists() else 0
    except SmqError:
        kept = 0
    removed = f" ({', '.join(gone)} removed: they are written once every row is done)" if gone else ""
    if kept == 0:
        sys.stderr.write(f"interrupted before any run finished: nothing was written{removed}\n")
    elif kept < total:
        sys.stderr.write(f"interrupted: {kept} of {total} rows are kept in {path}{removed}; rerun the same command "
                         "to resume\n")  # fmt: skip
    else:
        sys.stderr.write(
            f"interrupted while writing the outputs: all {total} rows are kept in {path}{removed}; rerun the same "
            "command to write summary.json and report.html (nothing is simulated again)\n"
        )
    raise typer.Exit(EXIT_INTERRUPTED)


def _run(spec: CampaignSpec, out: Path, workers: int | None, scheduler: str | None, criterion: object,
         quiet: bool) -> tuple[CampaignResult, str]:  # fmt: skip
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from smqtool.campaign import run_campaign
    from smqtool.parallel import open_backend

    columns = (TextColumn("{task.description}"), BarColumn(bar_width=20), MofNCompleteColumn(),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())  # fmt: skip
    with open_backend(workers, scheduler) as backend, Progress(*columns, console=err_console, disable=quiet) as bar:
        task = bar.add_task(f"runs ({backend.label})", total=spec.runs)

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total, description=f"runs ({backend.label})")

        result = run_campaign(spec, out, backend, criterion, progress)  # type: ignore[arg-type]
    return result, backend.description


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
    _check_options(runs, plant, workers, duration, solver)
    thresholds = parse_requirements(require)
    from smqtool.campaign import parse_success
    from smqtool.campaign.setup import build_campaign
    from smqtool.report.campaign import write_campaign_outputs

    criterion = parse_success(success)
    if out is not None:
        check_output_folder(out)
    spec = build_campaign(design, task, scenario, runs=runs, uncertainty=uncertainty, plant=plant, solver=solver,
                          duration=duration, gains=gains)  # fmt: skip
    refuse_without_hover(spec.platform)  # as a single run: exit 1 with one line, before any run
    out_dir = out or default_campaign_out(plant, spec.platform.name, spec.task.spec.name)
    check_output_folder(out_dir)
    try:
        result, where = _run(spec, out_dir, workers, scheduler, criterion, json_out or not err_console.is_terminal)
        files = write_campaign_outputs(spec, result, out_dir, criterion, dpi)
    except KeyboardInterrupt:
        _interrupted(out_dir, runs)
    import json

    doc = json.loads(files["summary"].read_text(encoding="utf-8"))
    failed = check_requirements(doc, thresholds)
    if json_out:
        sys.stdout.write(files["summary"].read_text(encoding="utf-8"))
    else:
        _render(spec, result, where, files | result.files)
    if failed:
        err_console.print(f"requirement not met: {safe('; '.join(failed))}", highlight=False)
        raise typer.Exit(EXIT_VERDICT)


def _render(spec: CampaignSpec, result: CampaignResult, where: str, files: dict[str, Path]) -> None:
    s = result.summary
    print_inputs({"design": spec.design_ref, "task": spec.task_ref, "scenario": spec.scenario_ref,
                  "uncertainty": spec.uncertainty.source if spec.uncertainty else ""})  # fmt: skip
    console.print(f"simulated: {escape(where)}", highlight=False, soft_wrap=True)
    console.print(
        f"{s.runs} runs ({result.evaluated} simulated, {result.resumed} resumed); success ({escape(s.criterion)}): "
        f"[bold]{s.success_rate:.4f}[/bold] ({s.successes} of {s.runs}), Wilson 95 % "
        f"[{s.wilson95[0]:.4f}, {s.wilson95[1]:.4f}]",
        highlight=False, soft_wrap=True,
    )  # fmt: skip
    for key in ("position_max_m", "attitude_max_deg"):
        st = s.metrics.get(key)
        if st is not None and st.n:
            console.print(f"  {key}: mean {st.mean:.4g}, p95 {st.p95:.4g}, p99 {st.p99:.4g}, max {st.max:.4g}",
                          highlight=False)  # fmt: skip
    for what in ("results", "summary", "report", "worst"):
        if what in files:
            console.print(f"wrote {what}: {escape(str(files[what]))}", soft_wrap=True, highlight=False)
