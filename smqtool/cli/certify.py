"""``smqtool certify-trajectory``: is a task feasible for a design at every sample, and how fast could it fly.

Calls :func:`smqtool.trajectory.certify.certify` (and :func:`smqtool.trajectory.time_scaling.time_scale`,
``--time-optimal``: :mod:`smqtool.cli._time_optimal`, ``--uncertainty``: :mod:`smqtool.robust.certify`);
the document is :func:`smqtool.report.documents.certification.certify_document`, the tables
:func:`smqtool.report.terminal.certification_lines`, the files :mod:`smqtool.report.certify_plot`.
"""

from __future__ import annotations

import math
from contextlib import nullcontext
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from smqtool._atomic import staged_folder
from smqtool.cli import _time_optimal as topt
from smqtool.cli._common import (
    EXIT_OK,
    EXIT_VERDICT,
    DpiOpt,
    JsonOpt,
    RequireOpt,
    SmqCommand,
    SolverOpt,
    app,
    bad_option,
    check_output_folder,
    console,
    print_inputs,
    print_json,
    verdict,
)
from smqtool.report.documents.requirements import check_requirements, parse_requirements

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.trajectory.certify import Certification
    from smqtool.trajectory.tasks.task import Task
    from smqtool.trajectory.time_scaling import TimeScaling
    from smqtool.trajectory.topp.run import TimeOptimalRun

#: Sample rate used when neither --samples nor --rate is given [Hz].
DEFAULT_RATE = 100.0


def _check_options(samples: int | None, rate: float | None, out: Path | None) -> None:
    """Reject impossible --samples/--rate/--out values (exit 2); --samples >= 2 is typer's."""
    if samples is not None and rate is not None:
        raise bad_option("--samples/--rate", "give one of them, not both")
    if rate is not None and not (rate > 0 and math.isfinite(rate)):
        raise bad_option("--rate", f"must be a finite number > 0, got {rate}")
    if out is not None:
        check_output_folder(out)


def _write_outputs(
    platform: Platform,
    tk: Task,
    cert: Certification,
    ts: TimeScaling | None,
    folder: Path,
    flags: tuple[bool, bool, bool],
    topt_args: tuple[int, float, float | None, float | None],
    dpi: int | None = None,
) -> tuple[TimeOptimalRun | None, dict[str, str]]:
    """Run the time-optimal retiming (when asked) and write every output file into ``folder``.

    ``flags``: (``--out`` given, ``--time-scale``, ``--time-optimal``).
    """
    from smqtool.report.certify_plot import write_certification_outputs, write_retimed_task

    with_report, time_scale, time_optimal = flags
    run: TimeOptimalRun | None = None
    run_outputs: dict[str, str] = {}
    outputs: dict[str, str] = {}
    if time_optimal:
        assert ts is not None
        run, run_outputs = topt.run(platform, tk, folder, *topt_args, ts, dpi=dpi)
    if with_report:
        from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

        written = write_certification_outputs(folder, platform, cert, feasible_sets(platform), dpi=dpi)
        outputs |= {k: str(v) for k, v in written.items()}
    outputs |= run_outputs
    if time_scale and ts is not None and ts.retimed is not None:
        outputs["retimed_task"] = write_retimed_task(platform, tk, ts, folder)
    return run, outputs


OutOpt = Annotated[
    Path | None,
    typer.Option(
        "--out",
        help="Write the CSV, the utilisation plot, the wrench-orbit figure (PNG) and the orbit's interactive "
        "3-D page (HTML, offline) here.",
    ),
]
TimeScaleOpt = Annotated[
    bool, typer.Option("--time-scale", help="Find the smallest uniform time scale alpha; write the retimed task.")
]
TimeOptimalOpt = Annotated[
    bool,
    typer.Option("--time-optimal", help="Retime along the path time-optimally; write and certify the retimed task."),
]
UncertaintyOpt = Annotated[
    str | None,
    typer.Option(
        "--uncertainty",
        help="Uncertainty file (or bundled name): certify for every parameter of the set (exact, or labelled "
        "conservative); with --time-scale also the robust alpha; with --time-optimal also the retiming for every "
        "parameter (exact; refused for a rotating task with a payload). The verdict is then the robust one.",
    ),
]


@app.command("certify-trajectory", cls=SmqCommand)
def certify_trajectory(
    design: Annotated[str, typer.Argument(help="Design file or bundled design name.")],
    task: Annotated[str, typer.Argument(help="Task file or bundled task name (designs/tasks).")],
    samples: Annotated[int | None, typer.Option("--samples", min=2, help="Number of samples N (>= 2).")] = None,
    rate: Annotated[float | None, typer.Option("--rate", help=f"Sample rate [Hz] (default {DEFAULT_RATE:g}).")] = None,
    json_out: JsonOpt = False,
    out: OutOpt = None,
    time_scale: TimeScaleOpt = False,
    solver: SolverOpt = "auto",
    time_optimal: TimeOptimalOpt = False,
    grid: topt.GridOpt = 200,
    safety: topt.SafetyOpt = 0.1,
    max_speed: topt.MaxSpeedOpt = None,
    max_accel: topt.MaxAccelOpt = None,
    dpi: DpiOpt = None,
    require: RequireOpt = None,
    uncertainty: UncertaintyOpt = None,
) -> None:
    """Certify a task sample by sample (exit 1 if not).

    Exit 0 certified, 1 not certified, 2 bad input. With --time-optimal the verdict is that of the retimed task
    (with --uncertainty too: the robust retimed task's robust certificate).
    """
    _check_options(samples, rate, out)
    thresholds = parse_requirements(require)  # a malformed one: exit 2 before any work
    topt_args = (grid, safety, max_speed, max_accel)
    if time_optimal:
        topt.validate_options(*topt_args)
    if samples is None and rate is None:
        rate = DEFAULT_RATE

    from smqtool.errors import ArgumentError
    from smqtool.io.loader import load_design
    from smqtool.report.documents.certification import certify_document
    from smqtool.trajectory.certify import certify
    from smqtool.trajectory.tasks.task import load_task
    from smqtool.trajectory.time_scaling import time_scale as find_time_scale

    loaded = load_design(design)
    platform = loaded.platform
    tk = load_task(task)
    unc = _load_uncertainty(uncertainty) if uncertainty is not None else None  # a bad file: exit 2 before any work
    if unc is not None and time_optimal:
        topt.robust_check(platform, tk, unc, grid)  # not exact (a rotating task with a payload): exit 2 now
    try:
        tk.times(samples, rate)  # the sample budget, named by the option that set it
    except ArgumentError as exc:
        raise bad_option("--samples" if samples is not None else "--rate", exc.problem) from None
    cert = certify(platform, tk, samples=samples, rate=rate, solver=solver)
    want_ts = time_scale or time_optimal
    ts = find_time_scale(platform, tk, samples=samples, rate=rate, solver=solver) if want_ts else None
    dest = out if out is not None else Path.cwd()
    writes = out is not None or (ts is not None and ts.retimed is not None) or time_optimal
    with staged_folder(dest) if writes else nullcontext(dest) as stage:  # every file, or none on Ctrl-C
        flags = (out is not None, time_scale, time_optimal)
        run, outputs = _write_outputs(platform, tk, cert, ts, stage, flags, topt_args, dpi)
        rto = topt.robust_run(platform, tk, unc, stage, topt_args, run) if unc is not None and time_optimal else None
        outputs |= rto.outputs if rto is not None else {}
    outputs = {k: str(dest / Path(v).name) for k, v in outputs.items()}

    doc = certify_document(platform.name, tk, cert, ts, run, outputs)
    robust = _robust(platform, tk, unc, samples, rate, time_scale) if unc is not None else None
    if robust is not None:
        robust |= {"time_optimal": topt.robust_dict(rto, outputs)} if rto is not None else {}
        doc["robust"] = robust
    failed = check_requirements(doc, thresholds)  # an unknown figure: exit 2 before anything is printed
    _report(json_out, doc, loaded.path, cert, ts, run, outputs, robust)
    ok = rto.certified if rto is not None else robust["certified"] if robust is not None else None
    ok = ok if ok is not None else run.certified if run is not None else cert.certified
    verdict(failed, ok)
    raise typer.Exit(EXIT_OK if ok else EXIT_VERDICT)


def _report(
    json_out: bool,
    doc: dict[str, Any],
    design_file: Any,
    cert: Certification,
    ts: TimeScaling | None,
    run: TimeOptimalRun | None,
    outputs: dict[str, str],
    robust: dict[str, Any] | None,
) -> None:
    """Print the JSON document, or the inputs, the tables and the robust line."""
    if json_out:
        print_json(doc)
        return
    from smqtool.report.terminal import certification_lines, robust_certificate_line, time_optimal_lines

    print_inputs({"design": design_file, "task": doc["task_file"]})
    lines = certification_lines(cert, ts, outputs) + (time_optimal_lines(run) if run is not None else [])
    for line in lines:
        console.print(line)
    if robust is not None:
        console.print(robust_certificate_line(robust), highlight=False)
    if robust is not None and "time_optimal" in robust:
        from smqtool.report.robust import robust_time_optimal_line

        console.print(robust_time_optimal_line(robust["time_optimal"]), highlight=False)


def _load_uncertainty(name: str) -> Any:
    """The ``--uncertainty`` file, read before any work or output (a bad one: exit 2 naming its field)."""
    from smqtool.robust.uncertainty_file import load_uncertainty

    return load_uncertainty(name)


def _robust(platform: Any, tk: Any, u: Any, samples: int | None, rate: float | None, alpha: bool) -> dict:
    """The robust certificate (and, with --time-scale, the robust alpha) as the JSON's ``robust`` object."""
    from smqtool.robust.certify import robust_certify
    from smqtool.robust.time_scale import robust_time_scale

    doc = robust_certify(platform, tk, u, samples=samples, rate=rate).to_dict()
    doc["uncertainty_file"] = u.source
    if alpha:
        doc["time_scale"] = robust_time_scale(platform, tk, u, samples=samples, rate=rate).to_dict()
    return doc
