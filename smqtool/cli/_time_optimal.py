"""``certify-trajectory --time-optimal``: option checks, the speed-profile figure, JSON and printing.

The run itself (retime, write, check) is :func:`smqtool.trajectory.topp.run.run_time_optimal`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.markup import escape

from smqtool.cli._common import bad_option, console
from smqtool.io.schema import MAX_MAGNITUDE
from smqtool.report.serialize import num

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.trajectory.tasks.task import Task
    from smqtool.trajectory.time_scaling import TimeScaling
    from smqtool.trajectory.topp.run import TimeOptimalRun


#: Smallest --max-speed [m/s] / --max-accel [m/s^2] (below it the retimed profile stalls numerically).
MIN_LIMIT = 1.0e-2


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

    The files are ``retimed_task`` and ``retimed_csv`` (the time-optimal task), ``time_optimal_task``
    (the same YAML, under a name that ``--time-scale``'s own ``retimed_task`` does not replace) and
    ``speed_profile`` (at ``dpi``, default 110).
    """
    from smqtool.report.figure_io import save_figure
    from smqtool.report.topp_plot import plot_speed_profile
    from smqtool.trajectory.topp.reachability import ToppLimits
    from smqtool.trajectory.topp.run import run_time_optimal

    limits = ToppLimits(safety=safety, max_speed=max_speed, max_accel=max_accel)
    r = run_time_optimal(platform, task, folder, limits, uniform, grid)
    outputs = dict(r.outputs)
    outputs["time_optimal_task"] = r.outputs["retimed_task"]
    try:
        plot = folder / f"{task.name}-speed-profile.png"
        title = f"{task.name} on {platform.name}: time-optimal speed profile"
        save_figure(plot_speed_profile(r.result, title, r.uniform_profile), plot, dpi=dpi or 110)
    except BaseException:
        for f in r.outputs.values():
            Path(f).unlink(missing_ok=True)
        raise
    outputs["speed_profile"] = str(plot)
    return r, outputs


def run_dict(r: TimeOptimalRun) -> dict[str, Any]:
    """The ``time_optimal`` JSON object (README)."""
    res = r.result
    return {
        "grid_intervals": int(res.s.size - 1),
        "safety": res.limits.safety,
        "max_speed_m_s": res.limits.max_speed,
        "max_accel_m_s2": res.limits.max_accel,
        "duration_s": res.duration,
        "uniform_status": r.uniform.status,
        "uniform_alpha": num(r.uniform.alpha),
        "uniform_duration_s": num(r.uniform_duration),
        "ratio_to_uniform": num(res.duration / r.uniform_duration) if r.uniform_duration > 0 else None,
        "runtime_s": r.runtime,
        "socp_solves": res.solves,
        "inaccurate_stages": r.inaccurate_stages,
        "check_samples": r.check_samples,
        "profile_infeasible_samples": r.profile.infeasible if r.profile else None,
        "profile_worst_utilisation": num(r.profile.worst_utilisation) if r.profile else None,
        "profile_error": r.profile_error or None,
        "retimed_certified": r.check.certified if r.check else None,
        "retimed_infeasible_samples": r.check.n_infeasible if r.check else None,
        "retimed_dense_samples": r.check.dense_samples if r.check else None,
        "retimed_dense_infeasible": r.check.dense_infeasible if r.check else None,
        "retimed_worst_time_s": r.check.worst.time if r.check else None,
        "retimed_error": r.check_error or None,
    }


def render(r: TimeOptimalRun) -> None:
    """Print the time-optimal summary."""
    from smqtool.trajectory.status import ScaleStatus

    res = r.result
    uni = (
        f"{r.uniform_duration:.3f} s (alpha = {r.uniform.alpha:.4g})"
        if r.uniform.status is ScaleStatus.SCALED
        else r.uniform.status
    )
    console.print(
        f"time optimal: {res.duration:.3f} s on a {res.s.size - 1}-interval grid (safety {res.limits.safety:g}; "
        f"{res.solves} SOCPs in {r.runtime:.2f} s); uniform time scaling: {escape(uni)}"
    )
    if r.profile is not None:
        console.print(
            f"  exact profile at {r.profile.samples} samples: {r.profile.infeasible} infeasible, "
            f"peak utilisation {100 * r.profile.worst_utilisation:.1f}%"
        )
    else:
        console.print(f"  exact profile check failed: {escape(r.profile_error)}")
    if r.check is not None:
        ok = "[green]certified[/green]" if r.check.certified else "[red]NOT certified[/red]"
        extra = (
            ""
            if r.check.certified
            else f" ({r.check.n_infeasible} infeasible; first worst at t = {r.check.worst.time:.3f} s)"
        )
        console.print(f"  retimed task at {r.check_samples} samples: {ok}{extra}")
    else:
        console.print(f"  retimed task: [red]certification failed[/red]: {escape(r.check_error)}")
