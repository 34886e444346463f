"""``certify-trajectory --time-optimal``: its options, their checks, and the run with its speed-profile figure.

The run itself (retime, write, check) is :func:`smqtool.trajectory.topp.run.run_time_optimal`, the figure
:func:`smqtool.report.topp_plot.write_speed_profile`, the JSON object
:func:`smqtool.report.documents.certification.time_optimal_dict`, the lines
:func:`smqtool.report.terminal.time_optimal_lines`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from smqtool.cli._common import bad_option
from smqtool.io.schema import MAX_MAGNITUDE

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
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
