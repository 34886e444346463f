"""``smqtool certify-trajectory``: is a task feasible for a design at every sample, and how fast could it fly.

Calls :func:`smqtool.robust.certification.certify_task` (the certificate, ``--time-scale``, ``--time-optimal``
and ``--uncertainty`` in one result); the document is
:func:`smqtool.report.documents.certification.task_certificate_document`, the lines
:func:`smqtool.report.terminal.task_certificate_lines`, the files
:func:`smqtool.report.certify_plot.write_certificate_files`.
"""

from __future__ import annotations

from contextlib import nullcontext
from functools import partial
from pathlib import Path
from typing import Annotated

import typer

from smqtool._atomic import staged_folder
from smqtool.cli._common import DpiOpt, JsonOpt, RequireOpt, SmqCommand, SolverOpt, app, check_output_folder, emit
from smqtool.limits import DEFAULT_RATE
from smqtool.report.documents.requirements import parse_requirements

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
GridOpt = Annotated[int, typer.Option("--grid", help="Time-optimal: grid intervals N (>= 2).")]
SafetyOpt = Annotated[float, typer.Option("--safety", help="Time-optimal: shrink lambda_bar and phi by this fraction.")]
MaxSpeedOpt = Annotated[
    float | None, typer.Option("--max-speed", help="Time-optimal: tracked-point speed limit [m/s].")
]
MaxAccelOpt = Annotated[
    float | None, typer.Option("--max-accel", help="Time-optimal: tracked-point acceleration limit [m/s^2].")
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
    grid: GridOpt = 200,
    safety: SafetyOpt = 0.1,
    max_speed: MaxSpeedOpt = None,
    max_accel: MaxAccelOpt = None,
    dpi: DpiOpt = None,
    require: RequireOpt = None,
    uncertainty: UncertaintyOpt = None,
) -> None:
    """Certify a task sample by sample (exit 1 if not).

    Exit 0 certified, 1 not certified, 2 bad input. With --time-optimal the verdict is that of the retimed task
    (with --uncertainty too: the robust retimed task's robust certificate).
    """
    from smqtool.robust.certification import certify_task, check_sampling, retiming_limits

    check_sampling(samples, rate)  # --samples >= 2 is typer's
    if out is not None:
        check_output_folder(out)
    thresholds = parse_requirements(require)  # a malformed one: exit 2 before any work
    retiming = retiming_limits(grid, safety, max_speed, max_accel) if time_optimal else None
    if samples is None and rate is None:
        rate = DEFAULT_RATE

    from smqtool.io.loader import load_design
    from smqtool.report.certify_plot import write_certificate_files
    from smqtool.report.documents.certification import task_certificate_document
    from smqtool.report.terminal import task_certificate_lines
    from smqtool.robust.uncertainty_file import load_uncertainty
    from smqtool.trajectory.tasks.task import load_task

    loaded = load_design(design)
    platform = loaded.platform
    tk = load_task(task)
    unc = load_uncertainty(uncertainty) if uncertainty is not None else None  # a bad file: exit 2 before any work
    dest = out if out is not None else Path.cwd()
    early = out is not None or time_optimal  # the retimings write their tasks while they run
    with staged_folder(dest) if early else nullcontext(dest) as stage:  # every file, or none on Ctrl-C
        # a robust retiming that is not exact, a sampling over the budget: exit 2 before any work
        c = certify_task(platform, tk, stage, samples=samples, rate=rate, solver=solver, time_scale=time_scale,
                         retiming=retiming, uncertainty=unc, sets=out is not None)  # fmt: skip
        ts = c.time_scaling
        late = not early and time_scale and ts is not None and ts.retimed is not None  # only --time-scale's task
        with staged_folder(dest) if late else nullcontext(stage) as folder:
            outputs = write_certificate_files(platform, tk, c, folder, out is not None, time_scale, dpi)
    outputs = {k: str(dest / Path(v).name) for k, v in outputs.items()}
    doc = task_certificate_document(platform.name, tk, c, outputs)
    inputs = {"design": loaded.path, "task": doc["task_file"]}
    lines = partial(task_certificate_lines, c, outputs, doc.get("robust"))
    emit(doc, json_out, lines, inputs=inputs, thresholds=thresholds, ok=c.certified)
