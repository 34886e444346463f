"""``certify-trajectory --time-optimal``: its options, their checks, and the run with its speed-profile figure.

The run itself (retime, write, check) is :func:`smqtool.trajectory.topp.run.run_time_optimal`, the figure
:func:`smqtool.report.topp_plot.write_speed_profile`, the JSON object
:func:`smqtool.report.documents.certification.time_optimal_dict`, the lines
:func:`smqtool.report.terminal.time_optimal_lines`. With ``--uncertainty`` too, the retiming for every
parameter of the set is :func:`smqtool.robust.time_optimal.run_robust_time_optimal` (its line:
:func:`smqtool.report.robust.robust_time_optimal_line`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from smqtool.cli._common import bad_option
from smqtool.io.schema import MAX_MAGNITUDE

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.robust.time_optimal import RobustTimeOptimalRun
    from smqtool.trajectory.tasks.task import Task
    from smqtool.trajectory.time_scaling import TimeScaling
    from smqtool.trajectory.topp.run import TimeOptimalRun


#: Smallest --max-speed [m/s] / --max-accel [m/s^2] (below it the retimed profile stalls numerically).
MIN_LIMIT = 1.0e-2

GridOpt = Annotated[int, typer.Option("--grid", help="Time-optimal: grid intervals N (>= 2).")]
SafetyOpt = Annotated[float, typer.Option("--safety", help="Time-optimal: shrink lambda_bar and phi by this fraction.")]
MaxSpeedOpt = Annotated[
    float | None, typer.Option("--max-speed", help="Time-optimal: tracked-point speed limit [m/s].")
]
MaxAccelOpt = Annotated[
    float | None, typer.Option("--max-accel", help="Time-optimal: tracked-point acceleration limit [m/s^2].")
]


def validate_options(grid: int, safety: float, max_speed: float | None, max_accel: float | None) -> None:
    """Reject impossible option values (exit 2)."""
    from smqtool.trajectory.topp.reachability import MAX_GRID

    if not 2 <= grid <= MAX_GRID:
        raise bad_option("--grid", f"must be in [2, {MAX_GRID:,}] (grid intervals), got {grid}")
    if not (0.0 <= safety < 1.0):
        raise bad_option("--safety", f"must be in [0, 1), got {safety}")
    for name, v, unit in (("--max-speed", max_speed, "m/s"), ("--max-accel", max_accel, "m/s^2")):
        if v is not None and not (MIN_LIMIT <= v <= MAX_MAGNITUDE):
            raise bad_option(name, f"must be in [{MIN_LIMIT:g}, {MAX_MAGNITUDE:g}] {unit}, got {v:g}")


def run(
    platform: Platform,
    task: Task,
    folder: Path,
    grid: int,
    safety: float,
    max_speed: float | None,
    max_accel: float | None,
    uniform: TimeScaling,
    dpi: int | None = None,
) -> tuple[TimeOptimalRun, dict[str, str]]:
    """Run the retiming and write ``<task>-speed-profile.png``; returns the run and the files written.

    The files are :func:`smqtool.report.topp_plot.write_speed_profile`'s (figure at ``dpi``, default 110).
    """
    from smqtool.report.topp_plot import write_speed_profile
    from smqtool.trajectory.topp.reachability import ToppLimits
    from smqtool.trajectory.topp.run import run_time_optimal

    limits = ToppLimits(safety=safety, max_speed=max_speed, max_accel=max_accel)
    r = run_time_optimal(platform, task, folder, limits, uniform, grid)
    return r, write_speed_profile(r, task.name, platform.name, folder, dpi)


def robust_check(platform: Platform, task: Task, u: Any, grid: int) -> None:
    """Refuse ``--uncertainty --time-optimal`` where it would not be exact, before any work (exit 2)."""
    from smqtool.robust.time_optimal import check_exact

    check_exact(platform, task, u, grid)


def robust_run(
    platform: Platform,
    task: Task,
    u: Any,
    folder: Path,
    topt_args: tuple[int, float, float | None, float | None],
    run: TimeOptimalRun | None,
) -> RobustTimeOptimalRun:
    """``--uncertainty --time-optimal``: the retiming for every vertex of ``u``, written into ``folder``."""
    from smqtool.robust.time_optimal import run_robust_time_optimal
    from smqtool.trajectory.topp.reachability import ToppLimits

    grid, safety, max_speed, max_accel = topt_args
    limits = ToppLimits(safety=safety, max_speed=max_speed, max_accel=max_accel)
    nominal = run.result.duration if run is not None else None
    return run_robust_time_optimal(platform, task, u, folder, limits, grid, nominal)


def robust_dict(r: RobustTimeOptimalRun, outputs: dict[str, str]) -> dict[str, Any]:
    """The ``robust.time_optimal`` JSON object, with the files where they end up (``outputs``)."""
    doc = r.to_dict()
    for key in ("robust_retimed_task", "robust_retimed_csv"):
        doc[key] = outputs.get(key) if doc[key] is not None else None
    return doc
