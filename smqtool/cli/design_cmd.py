"""``smqtool design sweep|optimize``: evaluate design families from a sweep file (docs/studio.md)."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, NoReturn

import typer
from rich.markup import escape
from rich.table import Table

from smqtool.cli import _common
from smqtool.cli._common import (
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_VERDICT,
    SmqCommand,
    app,
    bad_option,
    check_output_folder,
    console,
    err_console,
    print_inputs,
)
from smqtool.cli._interrupt import Interrupt

if TYPE_CHECKING:
    from smqtool.studio.optimize import OptimizeOutcome
    from smqtool.studio.sweep import SweepOutcome

design_app = typer.Typer(
    help="Design studio: sweep and optimise design families described by a sweep file (docs/studio.md).",
    no_args_is_help=True,
)
app.add_typer(design_app, name="design")

#: Environment variable naming a Dask scheduler (same as --scheduler).
SCHEDULER_ENV = "SMQTOOL_DASK_SCHEDULER"
#: Default budget of ``design optimize`` (objective evaluations).
OPTIMIZE_BUDGET = 5000

SweepArg = Annotated[Path, typer.Argument(help="Sweep file (YAML, docs/studio.md), e.g. designs/sweeps/*.yaml.")]
OutOpt = Annotated[Path, typer.Option("--out", help="Output folder (created; a rerun resumes what is there).")]
WorkersOpt = Annotated[
    int | None,
    typer.Option("--workers", help="Dask LocalCluster worker processes (default: the machine's cores); 0: serial."),
]
SchedulerOpt = Annotated[
    str | None,
    typer.Option("--scheduler", envvar=SCHEDULER_ENV, help="Address of an existing Dask scheduler (tcp://host:port)."),
]
DpiOpt = _common.DpiOpt
BudgetOpt = Annotated[int | None, typer.Option("--budget", help="Largest number of candidates (overrides the file).")]


def _check_out(out: Path, workers: int | None, budget: int | None) -> int:
    check_output_folder(out)  # before the progress bar and any work (issue 14: read-only --out)
    if budget is not None and budget < 1:
        raise bad_option("--budget", f"must be >= 1, got {budget}")
    n = (os.cpu_count() or 1) if workers is None else workers
    if n < 0:
        raise bad_option("--workers", f"must be >= 0 (0: serial, in this process), got {n}")
    return n


def _write_report(outcome: SweepOutcome, out: Path, dpi: int | None = None) -> Path:
    import numpy as np

    from smqtool._atomic import write_text_atomic
    from smqtool.design.loader import load_design
    from smqtool.report.feasible_plot import plot_feasible_sets
    from smqtool.report.studio import figure_png, sweep_figures, sweep_html
    from smqtool.wrenchset.force_moment_sets import feasible_sets

    spec = outcome.spec
    rows = outcome.rows
    front = np.array([r.index in set(outcome.pareto) for r in rows], dtype=bool)
    feasible = np.array([r.feasible for r in rows], dtype=bool)
    shown = [o.metric for o in spec.objectives] + [c.metric for c in spec.constraints]
    shown = list(dict.fromkeys(m for m in shown + ["mass_kg", "max_payload_kg", "hover_margin"] if m in spec.metrics))
    figs = sweep_figures(
        spec.parameter_names(),
        [r.params for r in rows],
        shown,
        [r.metrics for r in rows],
        [(o.sense, o.metric) for o in spec.objectives],
        feasible,
        front,
        spec.name,
    )
    pngs = [(cap, figure_png(f, dpi=dpi or 90)) for cap, f in figs]
    for idx, path in outcome.best:
        fig = plot_feasible_sets(feasible_sets(load_design(path).platform))
        pngs.append(
            (f"Feasible force and moment sets of candidate {idx} ({path.name})", figure_png(fig, dpi=dpi or 70))
        )
    by = {r.index: r for r in rows}
    head = ["candidate"] + spec.parameter_names() + shown
    table = [
        [str(i)]
        + [f"{by[i].params[p]:g}" for p in spec.parameter_names()]
        + [_fmt(by[i].metrics.get(m)) for m in shown]
        for i in outcome.pareto[:50]
    ]
    summary = [
        ("sweep file", spec.source),
        ("base design", str(spec.base)),
        ("candidates", f"{len(rows)} ({sum(r.status == 'ok' for r in rows)} ok, {int(feasible.sum())} feasible)"),
        ("constraints", "; ".join(c.text for c in spec.constraints) or "none"),
        ("objectives", "; ".join(f"{o.sense} {o.metric}" for o in spec.objectives) or "none"),
        ("Pareto front", f"{len(outcome.pareto)} candidates"),
    ]
    page = sweep_html(f"Design sweep {spec.name}", summary, head, table, pngs)
    return write_text_atomic(out / "report.html", page)


def _interrupted(message: str) -> NoReturn:
    """Exit 130 with ``message`` instead of the boundary's "no partial output was kept" (rows *are* kept)."""
    Interrupt.hit = Interrupt.reported = True  # the boundary then only sets the exit code
    sys.stderr.write(message + "\n")
    raise typer.Exit(EXIT_INTERRUPTED)


def plural(k: int, word: str) -> str:
    """``1 candidate``, ``2 candidates``."""
    return f"{k} {word}" if k == 1 else f"{k} {word}s"


def _fmt(v: object) -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return f"{float(v):.4g}"  # type: ignore[arg-type]


def _render_sweep(outcome: SweepOutcome, report: Path) -> None:
    spec = outcome.spec
    rows = outcome.rows
    bad: dict[str, int] = {}
    for r in rows:
        if r.status != "ok":
            bad[r.status] = bad.get(r.status, 0) + 1
    feas = sum(r.feasible for r in rows)
    extra = ", ".join(f"{n} {s}" for s, n in sorted(bad.items()))
    console.print(
        f"[bold]{escape(spec.name)}[/bold]: {len(rows)} candidates ({outcome.evaluated} evaluated, "
        f"{outcome.resumed} resumed); {feas} meet every constraint" + (f"; {escape(extra)}" if extra else "")
    )
    by = {r.index: r for r in rows}
    shown = list(dict.fromkeys([o.metric for o in spec.objectives] + [c.metric for c in spec.constraints]))
    t = Table(title=f"Pareto front ({len(outcome.pareto)} candidates, best first)", title_justify="left")
    for col in ["cand."] + spec.parameter_names() + shown:
        t.add_column(escape(col), justify="right")
    for i in outcome.pareto[:10]:
        r = by[i]
        t.add_row(
            str(i), *[f"{r.params[p]:g}" for p in spec.parameter_names()], *[_fmt(r.metrics.get(m)) for m in shown]
        )
    console.print(t)
    for what, p in list(outcome.files.items()) + [(f"best design {i}", p) for i, p in outcome.best]:
        console.print(f"wrote {what}: {escape(str(p))}")
    console.print(f"wrote report: {escape(str(report))}")


@design_app.command("sweep", cls=SmqCommand)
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
    n = _check_out(out, workers, budget)
    n_dpi = _common.parse_dpi(dpi)
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from smqtool.studio.backend import open_backend
    from smqtool.studio.spec import read_spec
    from smqtool.studio.sweep import plan, run_sweep

    spec = read_spec(sweep_file)
    plan(spec, budget)  # budget and sampling errors before any worker starts
    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
    )
    try:
        with open_backend(n, scheduler) as backend, Progress(*columns, console=err_console) as bar:
            task = bar.add_task(f"candidates ({backend.description})", total=None)

            def progress(done: int, total: int) -> None:
                bar.update(task, completed=done, total=total)

            outcome = run_sweep(spec, out, backend, budget=budget, progress=progress)
    except KeyboardInterrupt:
        _interrupted(f"interrupted: finished rows are kept in {out / 'results.csv'}; rerun the same command to resume")
    report = _write_report(outcome, out, n_dpi)
    print_inputs({"sweep": spec.source, "base design": spec.base})
    _render_sweep(outcome, report)
    raise typer.Exit(EXIT_OK if any(r.feasible for r in outcome.rows) else EXIT_VERDICT)


def _write_optimum(o: OptimizeOutcome, out: Path, dpi: int | None = None) -> dict[str, Path]:
    import numpy as np

    from smqtool._atomic import write_bytes_atomic
    from smqtool.design.design_writer import write_design
    from smqtool.design.sweep_table import write_table
    from smqtool.report.studio import figure_png, plot_convergence

    spec = o.spec
    obj = spec.objectives[0]
    params = ", ".join(f"{k} = {v:g}" for k, v in o.params.items())
    head = (
        f"Optimum of design sweep {spec.name} ({spec.source}) by smqtool design optimize\n"
        f"{params}\n{obj.sense} {obj.metric} = {o.result.metrics.get(obj.metric)}; "
        f"meets every constraint: {o.feasible}"
    )
    files = {"optimum": write_design(out / f"{spec.name}-optimum.yaml", o.doc, head)}
    names = spec.parameter_names()
    rows = [
        [str(h.generation), str(h.evaluations), "true" if h.feasible else "false"]
        + ["" if h.objective is None else repr(h.objective), repr(h.violation)]
        + [repr(h.best_params[n]) for n in names]
        for h in o.history
    ]
    files["history"] = write_table(
        out / "history.csv", ["generation", "evaluations", "feasible", obj.metric, "violation"] + names, rows
    )
    ev = np.array([h.evaluations for h in o.history], dtype=float)
    best = np.array([np.nan if h.objective is None or not h.feasible else h.objective for h in o.history])
    feas = np.array([h.feasible for h in o.history], dtype=bool)
    png = figure_png(plot_convergence(ev, best, feas, f"{obj.metric} ({obj.sense})"), dpi=dpi or 90)

    def save(p: Path) -> None:
        p.write_bytes(png)

    files["convergence plot"] = write_bytes_atomic(out / "convergence.png", save)
    return files


@design_app.command("optimize", cls=SmqCommand)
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
    n = _check_out(out, workers, budget)
    n_dpi = _common.parse_dpi(dpi)
    from smqtool.studio.backend import open_backend
    from smqtool.studio.optimize import optimize
    from smqtool.studio.spec import read_spec

    spec = read_spec(sweep_file)
    with err_console.status("differential evolution ..."), open_backend(n, scheduler) as backend:
        o = optimize(spec, backend, budget if budget is not None else spec.budget or OPTIMIZE_BUDGET)
    files = _write_optimum(o, out, n_dpi)
    print_inputs({"sweep": spec.source, "base design": spec.base})
    obj = spec.objectives[0]
    verdict = "[green]meets every constraint[/green]" if o.feasible else "[red]does NOT meet the constraints[/red]"
    console.print(
        f"[bold]{escape(spec.name)}[/bold]: optimum after {plural(o.generations, 'generation')}, "
        f"{plural(o.evaluations, 'evaluation')} ({escape(o.message)}); {verdict}"
    )
    console.print("  " + escape(", ".join(f"{k} = {v:.6g}" for k, v in o.params.items())))
    console.print(
        f"  {obj.sense} {escape(obj.metric)} = {_fmt(o.result.metrics.get(obj.metric))}"
        + "".join(
            f"; {escape(c.text)}: {'yes' if v else 'no'}" for c, v in zip(spec.constraints, o.verdicts, strict=True)
        )
    )
    for what, p in files.items():
        console.print(f"wrote {what}: {escape(str(p))}")
    raise typer.Exit(EXIT_OK if o.feasible else EXIT_VERDICT)
