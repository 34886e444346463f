"""``smqtool design sweep|optimize``: evaluate design families from a sweep file (docs/studio.md).

Calls :func:`smqtool.studio.sweep.run_sweep` and :func:`smqtool.studio.optimize.optimize` on the Dask
backend (:func:`smqtool.parallel.open_backend`); the files are :mod:`smqtool.report.studio`, the
lines :func:`smqtool.report.terminal.sweep_lines` and :func:`~smqtool.report.terminal.optimum_lines`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape

from smqtool.cli._common import (
    SCHEDULER_ENV,
    DpiOpt,
    SmqCommand,
    app,
    check_output_folder,
    console,
    emit,
    err_console,
    print_inputs,
)
from smqtool.cli._interrupt import kept_interrupted

if TYPE_CHECKING:
    from smqtool.studio.spec import SweepSpec

design_app = typer.Typer(
    help="Design studio: sweep and optimise design families described by a sweep file (docs/studio.md).",
    no_args_is_help=True,
)
app.add_typer(design_app, name="design")

SweepArg = Annotated[
    Path,
    typer.Argument(
        help="Sweep file (YAML, docs/studio.md), or the name of one in ./designs/sweeps/ or bundled "
        "(e.g. polygon-payload)."
    ),
]
OutOpt = Annotated[Path, typer.Option("--out", help="Output folder (created; a rerun resumes what is there).")]
WorkersOpt = Annotated[
    int | None,
    typer.Option(
        "--workers",
        min=0,
        help="Dask LocalCluster worker processes; 0: serial. Default: serial, then one worker per core "
        "if the work left is worth the cluster's start-up (docs/studio.md).",
    ),
]
SchedulerOpt = Annotated[
    str | None,
    typer.Option("--scheduler", envvar=SCHEDULER_ENV, help="Address of an existing Dask scheduler (tcp://host:port)."),
]
BudgetOpt = Annotated[
    int | None, typer.Option("--budget", min=1, help="Largest number of candidates (overrides the file).")
]


def _read(sweep_file: Path, out: Path, workers: int | None) -> SweepSpec:
    """Check --out (--budget >= 1 and --workers >= 0 are typer's), warn of more workers than cores, read the file."""
    check_output_folder(out)  # before the progress bar and any work (issue 14: read-only --out)
    from smqtool.report.studio import workers_warning
    from smqtool.studio.spec import read_spec

    if (warning := workers_warning(workers)) is not None:
        err_console.print(warning, highlight=False, soft_wrap=True)
    return read_spec(sweep_file)


def _inputs(spec: SweepSpec) -> dict[str, object]:
    """The files a sweep reads: the sweep file and its base design."""
    return {"sweep": spec.source, "base design": spec.base}


@design_app.command("sweep", cls=SmqCommand, short_help="Evaluate every candidate of a sweep file.")
def sweep_cmd(
    sweep_file: SweepArg,
    out: OutOpt,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    budget: BudgetOpt = None,
    dpi: DpiOpt = None,
) -> None:
    """Evaluate every candidate of a sweep: results.csv, pareto.csv, best/*.yaml, report.html.

    Exit 0 when some candidate meets every constraint, 1 when none does, 2 on bad input, 130 when interrupted
    (finished rows are kept; rerun the same command to resume).
    """
    spec = _read(sweep_file, out, workers)
    from smqtool.report.console.progress import backend_bar
    from smqtool.report.studio import write_sweep_report
    from smqtool.report.terminal import interrupted_sweep_message, sweep_lines
    from smqtool.studio.outputs import best_design_sets
    from smqtool.studio.sweep import interrupted, plan, run_sweep

    plan(spec, budget)  # budget and sampling errors before any worker starts
    try:
        with backend_bar(workers, scheduler, "candidates", None) as (backend, progress):
            outcome = run_sweep(spec, out, backend, budget=budget, progress=progress)
        report = write_sweep_report(outcome, best_design_sets(outcome), out, dpi)
    except KeyboardInterrupt:  # the finished rows are kept, the derived outputs removed
        kept_interrupted(interrupted_sweep_message(*interrupted(spec, out, budget), out / "results.csv"))
    lines = [f"evaluated: {escape(backend.description)}", *sweep_lines(outcome, report, console)]
    ok = any(r.feasible for r in outcome.rows)
    emit(None, False, lambda: lines, inputs=_inputs(spec), ok=ok, highlight=False, soft_wrap=True)


@design_app.command("optimize", cls=SmqCommand, short_help="Optimise a sweep's bounded parameters.")
def optimize_cmd(
    sweep_file: SweepArg,
    out: OutOpt,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    budget: BudgetOpt = None,
    dpi: DpiOpt = None,
) -> None:
    """Optimise the bounded parameters for the one objective under the constraints (differential evolution).

    Writes <name>-optimum.yaml, history.csv and convergence.png. Exit 0 when the optimum meets every constraint,
    1 when it does not, 2 on bad input.
    """
    spec = _read(sweep_file, out, workers)
    from smqtool.parallel import open_backend
    from smqtool.report.studio import write_optimum
    from smqtool.report.terminal import optimum_lines
    from smqtool.studio.optimize import optimize

    with err_console.status("differential evolution ..."), open_backend(workers, scheduler) as backend:
        o = optimize(spec, backend, budget)
    files = write_optimum(o, out, dpi)  # interrupted: removes what it wrote (no partial output is kept)
    print_inputs(_inputs(spec))
    console.print(f"evaluated: {escape(backend.description)}", highlight=False, soft_wrap=True)
    emit(None, False, lambda: optimum_lines(o, files), ok=o.feasible)
