"""``certify-trajectory --time-optimal``: retime a task time-optimally, write it, certify it, report.

Only orchestration and printing; the maths is in :mod:`smqtool.trajectory.topp`,
:mod:`smqtool.trajectory.path_dynamics` and :mod:`smqtool.trajectory.topp_retime`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.markup import escape

from smqtool.cli._common import bad_option, console
from smqtool.errors import InfeasibleError, SolverError, TaskError

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.trajectory.certify import Certification, TimeScaling
    from smqtool.trajectory.task import Task
    from smqtool.trajectory.topp import ToppResult
    from smqtool.trajectory.topp_retime import ProfileCheck

#: Default grid intervals, safety margin and certification oversampling (README).
DEFAULT_GRID = 200
DEFAULT_SAFETY = 0.1
CHECK_FACTOR = 4


@dataclass(frozen=True)
class TimeOptimalRun:
    """Everything ``--time-optimal`` computed (see :func:`run_time_optimal`)."""

    result: ToppResult
    runtime: float
    uniform: TimeScaling
    uniform_duration: float
    profile: ProfileCheck | None
    profile_error: str
    check: Certification | None
    check_error: str
    check_samples: int
    outputs: dict[str, str]


def validate_options(grid: int, safety: float, max_speed: float | None, max_accel: float | None) -> None:
    """Reject impossible option values (exit 2)."""
    if grid < 2:
        raise bad_option("--grid", f"must be >= 2, got {grid}")
    if not (0.0 <= safety < 1.0):
        raise bad_option("--safety", f"must be in [0, 1), got {safety}")
    for name, v in (("--max-speed", max_speed), ("--max-accel", max_accel)):
        if v is not None and not (v > 0 and math.isfinite(v)):
            raise bad_option(name, f"must be a finite number > 0, got {v}")


def run_time_optimal(
    platform: Platform,
    task: Task,
    folder: Path,
    grid: int,
    safety: float,
    max_speed: float | None,
    max_accel: float | None,
    uniform: TimeScaling,
) -> TimeOptimalRun:
    """Retime, write ``<task>-time-optimal.{csv,yaml}`` and ``<task>-speed-profile.png``, certify.

    Raises
    ------
    TaskError
        No path (hover) or no retiming exists (start/end infeasible at rest, ...).
    """
    from smqtool.report.topp_plot import plot_speed_profile
    from smqtool.trajectory.certify import certify
    from smqtool.trajectory.path_dynamics import geometric_path
    from smqtool.trajectory.topp import ToppLimits, time_optimal
    from smqtool.trajectory.topp_retime import check_profile, uniform_profile, write_retimed_task

    path = geometric_path(task)
    limits = ToppLimits(safety=safety, max_speed=max_speed, max_accel=max_accel)
    t0 = time.perf_counter()
    try:
        res = time_optimal(platform, path, grid, limits)
    except InfeasibleError as exc:
        raise TaskError(task.spec.source, "trajectory", str(exc)) from None
    runtime = time.perf_counter() - t0
    n_check = CHECK_FACTOR * (res.s.size - 1) + 1
    header = (
        f"Task {task.name} ({task.spec.source}) retimed time-optimally by smqtool certify-trajectory --time-optimal\n"
        f"for design {platform.name}: grid {res.s.size - 1} intervals, safety {safety:g}, "
        f"duration {res.duration:.6f} s (uniform time scaling: {uniform.reason})"
    )
    yaml_path, csv_path, retimed = write_retimed_task(platform, res, path, folder, header=header)
    outputs = {"retimed_task": str(yaml_path), "retimed_csv": str(csv_path)}
    try:
        plot = folder / f"{task.name}-speed-profile.png"
        ref = uniform_profile(path, uniform.alpha) if uniform.status == "scaled" else None
        plot_speed_profile(res, plot, f"{task.name} on {platform.name}: time-optimal speed profile", ref)
    except BaseException:
        yaml_path.unlink(missing_ok=True)
        csv_path.unlink(missing_ok=True)
        raise
    outputs["speed_profile"] = str(plot)
    profile, perr = None, ""
    try:
        profile = check_profile(platform, res, path, n_check)
    except SolverError as exc:
        perr = str(exc)
    check, cerr = None, ""
    try:
        check = certify(platform, retimed, samples=n_check)
    except SolverError as exc:
        cerr = str(exc)
    uniform_duration = uniform.alpha * task.duration if uniform.status == "scaled" else math.nan
    return TimeOptimalRun(res, runtime, uniform, uniform_duration, profile, perr, check, cerr, n_check, outputs)


def _num(x: float) -> float | str | None:
    if math.isnan(x):
        return None
    return "inf" if math.isinf(x) else x


def run_dict(r: TimeOptimalRun) -> dict[str, Any]:
    """The ``time_optimal`` JSON object (README)."""
    res = r.result
    inacc = sum(1 for s in res.status if s == "optimal_inaccurate")
    doc: dict[str, Any] = {
        "grid_intervals": int(res.s.size - 1),
        "safety": res.limits.safety,
        "max_speed_m_s": res.limits.max_speed,
        "max_accel_m_s2": res.limits.max_accel,
        "duration_s": res.duration,
        "uniform_status": r.uniform.status,
        "uniform_alpha": _num(r.uniform.alpha),
        "uniform_duration_s": _num(r.uniform_duration),
        "ratio_to_uniform": _num(res.duration / r.uniform_duration) if r.uniform_duration > 0 else None,
        "runtime_s": r.runtime,
        "socp_solves": res.solves,
        "inaccurate_stages": inacc,
        "check_samples": r.check_samples,
        "profile_infeasible_samples": r.profile.infeasible if r.profile else None,
        "profile_worst_utilisation": _num(r.profile.worst_utilisation) if r.profile else None,
        "profile_error": r.profile_error or None,
        "retimed_certified": r.check.certified if r.check else None,
        "retimed_infeasible_samples": r.check.n_infeasible if r.check else None,
        "retimed_dense_samples": r.check.dense_samples if r.check else None,
        "retimed_dense_infeasible": r.check.dense_infeasible if r.check else None,
        "retimed_worst_time_s": r.check.worst.time if r.check else None,
        "retimed_error": r.check_error or None,
    }
    return doc


def certified(r: TimeOptimalRun) -> bool:
    """The verdict of ``--time-optimal``: the written retimed task certifies at the check sampling."""
    return r.check is not None and r.check.certified


def render(r: TimeOptimalRun) -> None:
    """Print the time-optimal summary."""
    res = r.result
    uni = (
        f"{r.uniform_duration:.3f} s (alpha = {r.uniform.alpha:.4g})"
        if r.uniform.status == "scaled"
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
