"""``smqtool certify-trajectory``: is a task feasible for a design at every sample, and how fast could it fly."""

from __future__ import annotations

import math
from contextlib import nullcontext
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from smqtool._atomic import staged_folder
from smqtool.cli._common import (
    EXIT_OK,
    EXIT_VERDICT,
    DpiOpt,
    RequireOpt,
    SmqCommand,
    app,
    bad_option,
    check_output_folder,
    check_solver,
    console,
    err_console,
    parse_dpi,
    print_inputs,
    print_json,
    safe,
)
from smqtool.cli._require import check_requirements, parse_requirements
from smqtool.report.serialize import num

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.trajectory.certify import Certification
    from smqtool.trajectory.tasks.task import Task
    from smqtool.trajectory.time_scaling import TimeScaling
    from smqtool.trajectory.topp.run import TimeOptimalRun

#: Sample rate used when neither --samples nor --rate is given [Hz].
DEFAULT_RATE = 100.0


def _cert_dict(c: Certification, platform: Platform) -> dict[str, Any]:
    w = c.worst
    return {
        "certified": c.certified,
        "samples": int(c.t.size),
        "start_s": float(c.t[0]),
        "duration_s": float(c.t[-1] - c.t[0]),
        "solver": c.allocation.solver,
        "infeasible_samples": c.n_infeasible,
        "dense_check": {
            "samples": c.dense_samples,
            "infeasible": c.dense_infeasible,
            "first_infeasible_time_s": c.dense_first_infeasible_time,
        },
        "worst_sample": {
            "index": w.index,
            "time_s": w.time,
            "quadrotor": w.quadrotor,
            "limit": w.limit,
            "measure": w.measure,
            "value": num(w.value),
        },
        "quadrotors": [
            {
                "name": q.name,
                "peak_thrust_use": q.thrust_use,
                "peak_thrust_N": q.thrust,
                "peak_thrust_time_s": q.thrust_time,
                "peak_tilt_use": q.tilt_use,
                "peak_tilt_deg": math.degrees(q.tilt),
                "peak_tilt_time_s": q.tilt_time,
            }
            for q in c.peaks
        ],
    }


def _ts_dict(ts: TimeScaling) -> dict[str, Any]:
    from smqtool.trajectory.status import ScaleStatus
    from smqtool.trajectory.time_scaling import BELOW_FACTOR

    return {
        "status": ts.status,
        "alpha": num(ts.alpha),
        "speedup": num(ts.speedup),
        "reason": ts.reason,
        "limiting_time_s": ts.limiting_time if ts.status is not ScaleStatus.STATIC else None,
        "retimed_certified": ts.check.certified if ts.check is not None else None,
        "below_factor": BELOW_FACTOR,
        "below_certified": ts.below_certified,
    }


def _render(c: Certification, ts: TimeScaling | None, outputs: dict[str, str]) -> None:
    from smqtool.trajectory.status import Limit, Measure

    verdict = "[green]CERTIFIED[/green]" if c.certified else "[red]NOT CERTIFIED[/red]"
    console.print(
        f"[bold]{escape(c.task)}[/bold] on [bold]{escape(c.design)}[/bold]: {verdict} "
        f"({c.t.size} samples over {c.t[-1] - c.t[0]:.3f} s, {c.n_infeasible} infeasible; solver {c.allocation.solver})"
    )
    w = c.worst
    if c.dense_infeasible:
        console.print(
            f"[red]between the samples[/red]: {c.dense_infeasible} of {c.dense_samples} points of the dense check "
            f"are infeasible (first at t = {c.dense_first_infeasible_time:.3f} s): sample more densely to see them"
        )
    if w.measure is Measure.UTILISATION:
        use = f"{100 * w.value:.1f}% of its limit"
        console.print(f"worst sample: t = {w.time:.3f} s, {escape(w.quadrotor)} {w.limit} limit at {use}")
    elif w.limit is Limit.UNACTUATED:
        console.print(
            f"worst sample: t = {w.time:.3f} s needs a wrench along an unactuated direction "
            "(e.g. torque about the bar, Eq. (16)): infeasible at any speed"
        )
    elif math.isinf(w.value) and not c.static_feasible[w.index]:
        console.print(f"worst sample: t = {w.time:.3f} s is infeasible even at rest (static part G - F_e)")
    elif math.isinf(w.value):
        console.print(f"worst sample: t = {w.time:.3f} s: {escape(w.reason)}")
    else:
        console.print(
            f"worst sample: t = {w.time:.3f} s is infeasible; it alone needs {w.value:.3f}x slower, "
            f"where {escape(w.quadrotor)} hits its {w.limit} limit"
        )
    t = Table(title="Per-quadrotor peaks (feasible samples)", title_justify="left")
    for col in ("quad", "thrust N", "thrust %", "at s", "tilt deg", "tilt %", "at s"):
        t.add_column(escape(col), justify="right")
    for q in c.peaks:
        tt = "—" if q.thrust_time is None else f"{q.thrust_time:.3f}"
        at = "—" if q.tilt_time is None else f"{q.tilt_time:.3f}"
        t.add_row(
            escape(q.name),
            f"{q.thrust:.3f}",
            f"{100 * q.thrust_use:.1f}",
            tt,
            f"{math.degrees(q.tilt):.2f}",
            f"{100 * q.tilt_use:.1f}",
            at,
        )
    console.print(t)
    if ts is not None:
        console.print(f"time scale: {escape(ts.reason)}")
        if ts.check is not None and ts.below_certified is not None:
            ok = "certified" if ts.check.certified else "NOT certified"
            below = "NOT certified" if not ts.below_certified else "[red]certified (unexpected)[/red]"
            console.print(f"  check: retimed by alpha = {ts.alpha:.6g} {ok}; by 0.98 alpha {below}")
    for what, path in outputs.items():
        console.print(f"wrote {what}: {escape(path)}")


def _check_options(samples: int | None, rate: float | None, out: Path | None) -> None:
    """Reject impossible --samples/--rate/--out values (exit 2)."""
    if samples is not None and rate is not None:
        raise bad_option("--samples/--rate", "give one of them, not both")
    if samples is not None and samples < 2:
        raise bad_option("--samples", f"must be >= 2, got {samples}")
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
    with_report: bool,
    time_scale: bool,
    time_optimal: bool,
    topt_args: tuple[int, float, float | None, float | None],
    dpi: int | None = None,
) -> tuple[TimeOptimalRun | None, dict[str, str]]:
    """Run the time-optimal retiming (when asked) and write every output file into ``folder``."""
    run = None
    outputs: dict[str, str] = {}
    if time_optimal:
        from smqtool.cli import _time_optimal as topt

        assert ts is not None
        run, run_outputs = topt.run(platform, tk, folder, *topt_args, ts, dpi=dpi)
    if with_report:
        from smqtool.report.certify_plot import write_certification_outputs
        from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

        written = write_certification_outputs(folder, platform, cert, feasible_sets(platform), dpi=dpi)
        outputs |= {k: str(v) for k, v in written.items()}
    if run is not None:
        outputs |= run_outputs
    if time_scale and ts is not None and ts.retimed is not None:
        outputs["retimed_task"] = _write_time_scaled(platform, tk, ts, folder)
    return run, outputs


def _write_time_scaled(platform: Platform, tk: Task, ts: TimeScaling, folder: Path) -> str:
    """Write ``<task>-retimed.yaml`` (the task retimed by alpha) into ``folder``; returns its path."""
    from smqtool.trajectory.tasks.writer import write_task

    assert ts.retimed is not None
    header = (
        f"Task {tk.name} ({tk.spec.source}) retimed by smqtool certify-trajectory --time-scale\n"
        f"for design {platform.name}: alpha = {ts.alpha:.9g} (x_d(t / alpha)); {ts.reason}"
    )
    return str(write_task(ts.retimed.spec, folder / f"{tk.name}-retimed.yaml", header)[-1])


def _document(
    platform: Platform,
    tk: Task,
    cert: Certification,
    ts: TimeScaling | None,
    run: TimeOptimalRun | None,
    outputs: dict[str, str],
) -> dict[str, Any]:
    """The ``--json`` document (README); also the figures ``--require`` refers to."""
    from smqtool.cli import _time_optimal as topt

    doc: dict[str, Any] = {"design": platform.name, "task": tk.name, "task_file": tk.spec.source}
    doc |= _cert_dict(cert, platform)
    if ts is not None:
        doc["time_scale"] = _ts_dict(ts)
    if run is not None:
        doc["time_optimal"] = topt.run_dict(run)
    doc["outputs"] = outputs
    return doc


def _report(
    json_out: bool,
    doc: dict[str, Any],
    cert: Certification,
    ts: TimeScaling | None,
    run: TimeOptimalRun | None,
    outputs: dict[str, str],
) -> None:
    """Print the JSON document or the tables."""
    from smqtool.cli import _time_optimal as topt

    if json_out:
        print_json(doc)
    else:
        _render(cert, ts, outputs)
        if run is not None:
            topt.render(run)


GridOpt = Annotated[int, typer.Option("--grid", help="Time-optimal: grid intervals N (>= 2).")]
SafetyOpt = Annotated[float, typer.Option("--safety", help="Time-optimal: shrink lambda_bar and phi by this fraction.")]
MaxSpeedOpt = Annotated[
    float | None, typer.Option("--max-speed", help="Time-optimal: tracked-point speed limit [m/s].")
]
MaxAccelOpt = Annotated[
    float | None, typer.Option("--max-accel", help="Time-optimal: tracked-point acceleration limit [m/s^2].")
]


OutOpt = Annotated[
    Path | None,
    typer.Option(
        "--out",
        help="Write the CSV, the utilisation plot, the wrench-orbit figure (PNG) and the orbit's interactive "
        "3-D page (HTML, offline) here.",
    ),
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
        "conservative); with --time-scale also the robust alpha. The verdict is then the robust one.",
    ),
]


@app.command("certify-trajectory", cls=SmqCommand)
def certify_trajectory(
    design: Annotated[str, typer.Argument(help="Design file or bundled design name.")],
    task: Annotated[str, typer.Argument(help="Task file or bundled task name (designs/tasks).")],
    samples: Annotated[int | None, typer.Option("--samples", help="Number of samples N (>= 2).")] = None,
    rate: Annotated[float | None, typer.Option("--rate", help=f"Sample rate [Hz] (default {DEFAULT_RATE:g}).")] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON instead of tables.")] = False,
    out: OutOpt = None,
    time_scale: Annotated[
        bool, typer.Option("--time-scale", help="Find the smallest uniform time scale alpha; write the retimed task.")
    ] = False,
    solver: Annotated[str, typer.Option("--solver", help="Allocation solver (see smqtool allocate).")] = "auto",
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

    Exit 0 certified, 1 not certified, 2 bad input. With --time-optimal the verdict is that of the retimed task.
    """
    _check_options(samples, rate, out)
    check_solver(solver)
    n_dpi = parse_dpi(dpi)
    thresholds = parse_requirements(require)  # a malformed one: exit 2 before any work
    topt_args = (grid, safety, max_speed, max_accel)
    if time_optimal:
        from smqtool.cli import _time_optimal as topt

        topt.validate_options(*topt_args)
    if samples is None and rate is None:
        rate = DEFAULT_RATE

    from smqtool.errors import ArgumentError
    from smqtool.io.loader import load_design
    from smqtool.trajectory.certify import certify
    from smqtool.trajectory.tasks.task import load_task
    from smqtool.trajectory.time_scaling import time_scale as find_time_scale

    loaded = load_design(design)
    platform = loaded.platform
    tk = load_task(task)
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
        run, outputs = _write_outputs(
            platform, tk, cert, ts, stage, out is not None, time_scale, time_optimal, topt_args, n_dpi
        )
    outputs = {k: str(dest / Path(v).name) for k, v in outputs.items()}

    doc = _document(platform, tk, cert, ts, run, outputs)
    robust = _robust(platform, tk, uncertainty, samples, rate, time_scale) if uncertainty is not None else None
    if robust is not None:
        doc["robust"] = robust
    failed = check_requirements(doc, thresholds)  # an unknown figure: exit 2 before anything is printed
    if not json_out:
        print_inputs({"design": loaded.path, "task": tk.spec.source})
    _report(json_out, doc, cert, ts, run, outputs)
    if failed:
        err_console.print(f"requirement not met: {safe('; '.join(failed))}", highlight=False)
    verdict = run.certified if run is not None else cert.certified
    if robust is not None:
        verdict = robust["certified"]
        if not json_out:
            console.print(_robust_line(robust), highlight=False)
    raise typer.Exit(EXIT_OK if verdict and not failed else EXIT_VERDICT)


def _robust(platform: Any, tk: Any, name: str, samples: int | None, rate: float | None, alpha: bool) -> dict:
    """The robust certificate (and, with --time-scale, the robust alpha) as the JSON's ``robust`` object."""
    from smqtool.robust.certify import robust_certify
    from smqtool.robust.time_scale import robust_time_scale
    from smqtool.robust.uncertainty_file import load_uncertainty

    u = load_uncertainty(name)
    doc = robust_certify(platform, tk, u, samples=samples, rate=rate).to_dict()
    doc["uncertainty_file"] = u.source
    if alpha:
        doc["time_scale"] = robust_time_scale(platform, tk, u, samples=samples, rate=rate).to_dict()
    return doc


def _robust_line(r: dict) -> str:
    """One line: the robust verdict, its witness, and the robust alpha."""
    text = f"robust ({r['uncertainty']}, {r['vertices']} vertices): {r['verdict']}"
    w = r["witness"]
    if w is not None:
        where = f"payload {w['payload_kg']:g} kg at {w['payload_com_m']}"
        text += f"; witness: {where}, t = {w['time_s']:.3f} s, {w['quadrotor']} ({w['reason']})"
    ts = r.get("time_scale")
    if ts is not None:
        text += f"; robust alpha = {ts['alpha']:.6g}" if ts["alpha"] is not None else f"; no alpha: {ts['reason']}"
    return text
