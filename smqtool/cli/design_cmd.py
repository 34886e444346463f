"""``smqtool design sweep|optimize``: evaluate design families from a sweep file (docs/studio.md)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, NoReturn

import typer
from rich.markup import escape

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
    from smqtool.studio.spec import SweepSpec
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
        help="Dask LocalCluster worker processes; 0: serial. Default: serial, then one worker per core "
        "if the work left is worth the cluster's start-up (docs/studio.md).",
    ),
]
SchedulerOpt = Annotated[
    str | None,
    typer.Option("--scheduler", envvar=SCHEDULER_ENV, help="Address of an existing Dask scheduler (tcp://host:port)."),
]
DpiOpt = _common.DpiOpt
BudgetOpt = Annotated[int | None, typer.Option("--budget", help="Largest number of candidates (overrides the file).")]


def _check_out(out: Path, workers: int | None, budget: int | None) -> int | None:
    """Check --out, --budget and --workers; returns the workers (None: automatic)."""
    check_output_folder(out)  # before the progress bar and any work (issue 14: read-only --out)
    if budget is not None and budget < 1:
        raise bad_option("--budget", f"must be >= 1, got {budget}")
    if workers is not None and workers < 0:
        raise bad_option("--workers", f"must be >= 0 (0: serial, in this process), got {workers}")
    from smqtool.parallel import cores

    n_cores = cores()
    if workers is not None and workers > n_cores:
        err_console.print(
            f"warning: --workers {workers} is more than the {plural(n_cores, 'core')} of this machine: the extra "
            "worker processes only add start-up time and memory (leave --workers out to let the command choose)",
            highlight=False,
            soft_wrap=True,
        )
    return workers


def _write_report(outcome: SweepOutcome, out: Path, dpi: int | None = None) -> Path:

    from smqtool._atomic import write_text_atomic
    from smqtool.io.loader import load_design
    from smqtool.report.feasible_plot import plot_feasible_sets
    from smqtool.report.studio import figure_png, outcome_figures, sweep_html
    from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

    spec = outcome.spec
    shown = [o.metric for o in spec.objectives] + [c.metric for c in spec.constraints]
    shown = list(dict.fromkeys(m for m in shown + ["mass_kg", "max_payload_kg", "hover_margin"] if m in spec.metrics))
    figs = outcome_figures(outcome, shown)
    rows = outcome.rows
    feasible = [r.feasible for r in rows]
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
        ("candidates", f"{len(rows)} ({sum(r.status == 'ok' for r in rows)} ok, {sum(feasible)} feasible)"),
        ("constraints", "; ".join(c.text for c in spec.constraints) or "none"),
        ("objectives", "; ".join(f"{o.sense} {o.metric}" for o in spec.objectives) or "none"),
        ("Pareto front", plural(len(outcome.pareto), "candidate")),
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


def _render_front(outcome: SweepOutcome) -> None:
    from smqtool.report.studio import candidate_tables

    spec = outcome.spec
    by = {r.index: r for r in outcome.rows}
    shown = list(dict.fromkeys([o.metric for o in spec.objectives] + [c.metric for c in spec.constraints]))
    names = spec.parameter_names() + shown
    idx = outcome.pareto[:10]
    cells = [[f"{by[i].params[p]:g}" for p in spec.parameter_names()] + [_fmt(by[i].metrics.get(m)) for m in shown]
             for i in idx]  # fmt: skip
    more = f", the first {len(idx)} shown" if len(outcome.pareto) > len(idx) else ""
    title = f"Pareto front ({plural(len(outcome.pareto), 'candidate')}, best first{more})"
    for t in candidate_tables(console, title, names, [str(i) for i in idx], cells):
        console.print(t)


def _render_shortfall(outcome: SweepOutcome) -> None:
    """No candidate meets the constraints: which failed for how many, and which candidate came closest."""
    from smqtool.studio.sweep import shortfall

    spec = outcome.spec
    sf = shortfall(spec, outcome.rows)
    n_ok = len(outcome.rows) - sum(k for _, k in sf.statuses)
    console.print(
        f"[red]no candidate meets every constraint[/red] ({n_ok} of {len(outcome.rows)} with status ok):",
        highlight=False,
    )
    for status, k in sf.statuses:
        console.print(f"  {plural(k, 'candidate')} {escape(status)} (no constraint can be met)", highlight=False)
    for text, k in sf.failed:
        console.print(f"  {escape(text)}: failed by {k} of the {n_ok} ok", highlight=False)
    if sf.closest is None:
        return
    r = next(r for r in outcome.rows if r.index == sf.closest)
    params = ", ".join(f"{k} = {v:g}" for k, v in r.params.items())
    values = "; ".join(
        f"{c.metric} = {_fmt(r.metrics.get(c.metric))} ({'met' if ok else 'needs ' + c.text})"
        for c, ok in zip(spec.constraints, r.verdicts, strict=True)
    )
    console.print(
        f"  closest: candidate {r.index} ({escape(params)}): {escape(values)}"
        f" (total normalised violation {sf.closest_violation:.3g})",
        highlight=False,
    )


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
        f"[bold]{escape(spec.name)}[/bold]: {plural(len(rows), 'candidate')} ({outcome.evaluated} evaluated, "
        f"{outcome.resumed} resumed); {feas} {'meets' if feas == 1 else 'meet'} every constraint"
        + (f"; {escape(extra)}" if extra else ""),
        soft_wrap=True,
    )
    if outcome.pareto:
        _render_front(outcome)
    elif spec.constraints and not feas:
        _render_shortfall(outcome)
    for what, p in list(outcome.files.items()) + [(f"best design {i}", p) for i, p in outcome.best]:
        console.print(f"wrote {what}: {escape(str(p))}", soft_wrap=True)
    console.print(f"wrote report: {escape(str(report))}", soft_wrap=True)


def _interrupted_sweep(spec: SweepSpec, out: Path, budget: int | None) -> NoReturn:
    """The truth about what an interrupted sweep left in ``out`` (the derived outputs are removed)."""
    from smqtool.studio.sweep import discard_derived, kept_rows

    gone = discard_derived(out)
    kept, total = kept_rows(spec, out, budget)
    results = out / "results.csv"
    if not results.exists():
        _interrupted("interrupted before any candidate finished: nothing was written")
    removed = f" ({', '.join(gone)} removed: they are written once every row is done)" if gone else ""
    if kept < total:
        _interrupted(
            f"interrupted: {kept} of {total} rows are kept in {results}{removed}; rerun the same command to resume"
        )
    _interrupted(
        f"interrupted while writing the outputs: all {total} rows are kept in {results}{removed}; rerun the same "
        "command to write pareto.csv, best/ and report.html (nothing is evaluated again)"
    )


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

    from smqtool.parallel import open_backend
    from smqtool.studio.spec import read_spec
    from smqtool.studio.sweep import plan, run_sweep

    spec = read_spec(sweep_file)
    plan(spec, budget)  # budget and sampling errors before any worker starts
    columns = (
        TextColumn("{task.description}"),
        BarColumn(bar_width=20),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
    )
    try:
        with open_backend(n, scheduler) as backend, Progress(*columns, console=err_console) as bar:
            task = bar.add_task(f"candidates ({backend.label})", total=None)

            def progress(done: int, total: int) -> None:
                bar.update(task, completed=done, total=total, description=f"candidates ({backend.label})")

            outcome = run_sweep(spec, out, backend, budget=budget, progress=progress)
        report = _write_report(outcome, out, n_dpi)
    except KeyboardInterrupt:
        _interrupted_sweep(spec, out, budget)
    print_inputs({"sweep": spec.source, "base design": spec.base})
    console.print(f"evaluated: {escape(backend.description)}", highlight=False, soft_wrap=True)
    _render_sweep(outcome, report)
    raise typer.Exit(EXIT_OK if any(r.feasible for r in outcome.rows) else EXIT_VERDICT)


def _write_optimum(o: OptimizeOutcome, out: Path, dpi: int | None, files: dict[str, Path]) -> None:
    """Write the optimum's files into ``files`` as they are written (so an interrupted write can be undone)."""
    import numpy as np

    from smqtool._atomic import write_bytes_atomic
    from smqtool.io.design_writer import write_design
    from smqtool.io.sweep_table import write_table
    from smqtool.report.studio import figure_png, plot_convergence

    spec = o.spec
    obj = spec.objectives[0]
    params = ", ".join(f"{k} = {v:g}" for k, v in o.params.items())
    head = (
        f"Optimum of design sweep {spec.name} ({spec.source}) by smqtool design optimize\n"
        f"{params}\n{obj.sense} {obj.metric} = {o.result.metrics.get(obj.metric)}; "
        f"meets every constraint: {o.feasible}"
    )
    files["optimum"] = write_design(out / f"{spec.name}-optimum.yaml", o.doc, head)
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
    n = _check_out(out, workers, budget)
    n_dpi = _common.parse_dpi(dpi)
    from smqtool.parallel import open_backend
    from smqtool.studio.optimize import optimize
    from smqtool.studio.spec import read_spec

    spec = read_spec(sweep_file)
    with err_console.status("differential evolution ..."), open_backend(n, scheduler) as backend:
        o = optimize(spec, backend, budget if budget is not None else spec.budget or OPTIMIZE_BUDGET)
        evaluated = backend.description
    files: dict[str, Path] = {}
    try:
        _write_optimum(o, out, n_dpi, files)
    except KeyboardInterrupt:
        for f in files.values():  # the boundary then says, truthfully, that no partial output was kept
            f.unlink(missing_ok=True)
        raise
    print_inputs({"sweep": spec.source, "base design": spec.base})
    console.print(f"evaluated: {escape(evaluated)}", highlight=False, soft_wrap=True)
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
