"""One time-optimal retiming run: retime a task along its path, write the retimed task, check it.

This is what ``certify-trajectory --time-optimal`` computes (the CLI parses,
calls :func:`run_time_optimal`, plots with :mod:`smqtool.report.topp_plot` and
prints): the TOPP profile (:mod:`smqtool.trajectory.topp.reachability`), the retimed task
written as ``<task>-time-optimal.{yaml,csv}``
(:mod:`smqtool.trajectory.topp.retime`), the exact profile checked between
grid points, and the written task certified at CHECK_FACTOR times the grid.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import InfeasibleError, SolverError, TaskError
from smqtool.model.platform import Platform
from smqtool.trajectory.certify import Certification, certify
from smqtool.trajectory.status import ScaleStatus, StageStatus
from smqtool.trajectory.tasks.task import Task
from smqtool.trajectory.time_scaling import TimeScaling
from smqtool.trajectory.topp.path_dynamics import GeometricPath, geometric_path
from smqtool.trajectory.topp.reachability import ToppLimits, ToppResult, time_optimal
from smqtool.trajectory.topp.retime import ProfileCheck, check_profile, uniform_profile, write_retimed_task

FloatArray = NDArray[np.float64]

__all__ = ["CHECK_FACTOR", "DEFAULT_GRID", "DEFAULT_SAFETY", "TimeOptimalRun", "run_time_optimal"]

#: Default grid intervals, safety margin and certification oversampling (README).
DEFAULT_GRID = 200
DEFAULT_SAFETY = 0.1
CHECK_FACTOR = 4


@dataclass(frozen=True)
class TimeOptimalRun:
    """Everything one time-optimal run computed (see :func:`run_time_optimal`).

    Attributes
    ----------
    result : ToppResult
        The profile.
    path : GeometricPath
        The task's path it runs along.
    runtime : float
        Wall time of the retiming [s].
    uniform : TimeScaling
        The uniform time scaling it is compared with.
    uniform_duration : float
        alpha T of the uniformly scaled task [s]; NaN unless ``uniform`` is ``scaled``.
    uniform_profile : (ndarray, ndarray) or None
        s and s_dot [1/s] of the uniformly scaled task, shapes (k,) (for the plot); None unless ``scaled``.
    profile : ProfileCheck or None
        The exact profile checked at ``check_samples`` times; None when its allocation failed.
    profile_error : str
        Why that check failed ("" otherwise).
    check : Certification or None
        Certification of the written task at ``check_samples``; None when it failed.
    check_error : str
        Why the certification failed ("" otherwise).
    check_samples : int
        CHECK_FACTOR * N + 1 for an N-interval grid.
    outputs : dict of str to str
        Files written: ``retimed_task`` (YAML) and ``retimed_csv`` (profile).
    """

    result: ToppResult
    path: GeometricPath
    runtime: float
    uniform: TimeScaling
    uniform_duration: float
    uniform_profile: tuple[FloatArray, FloatArray] | None
    profile: ProfileCheck | None
    profile_error: str
    check: Certification | None
    check_error: str
    check_samples: int
    outputs: dict[str, str]

    @property
    def inaccurate_stages(self) -> int:
        """Forward-pass stages solved at reduced accuracy."""
        return sum(1 for s in self.result.status if s is StageStatus.OPTIMAL_INACCURATE)

    @property
    def certified(self) -> bool:
        """The verdict: the written retimed task certifies at the check sampling."""
        return self.check is not None and self.check.certified


def run_time_optimal(
    platform: Platform,
    task: Task,
    folder: Path,
    limits: ToppLimits,
    uniform: TimeScaling,
    grid: int = DEFAULT_GRID,
) -> TimeOptimalRun:
    """Retime ``task`` time-optimally, write ``<task>-time-optimal.{csv,yaml}`` into ``folder``, check it.

    Parameters
    ----------
    platform : Platform
    task : Task
    folder : Path
        Output folder (created when needed).
    limits : ToppLimits
        Safety margin and optional speed/acceleration limits.
    uniform : TimeScaling
        The task's uniform time scaling (for the comparison and the file header).
    grid : int
        Grid intervals N >= 2.

    Raises
    ------
    TaskError
        No path (hover) or no retiming exists (start/end infeasible at rest, ...).
    ArgumentError
        Impossible grid or limits.
    """
    path = geometric_path(task)
    t0 = time.perf_counter()
    try:
        res = time_optimal(platform, path, grid, limits)
    except InfeasibleError as exc:
        raise TaskError(task.spec.source, "trajectory", str(exc)) from None
    runtime = time.perf_counter() - t0
    n_check = CHECK_FACTOR * (res.s.size - 1) + 1
    header = (
        f"Task {task.name} ({task.spec.source}) retimed time-optimally by smqtool certify-trajectory --time-optimal\n"
        f"for design {platform.name}: grid {res.s.size - 1} intervals, safety {limits.safety:g}, "
        f"duration {res.duration:.6f} s (uniform time scaling: {uniform.reason})"
    )
    scaled = uniform.status is ScaleStatus.SCALED
    ref = uniform_profile(path, uniform.alpha) if scaled else None
    yaml_path, csv_path, retimed = write_retimed_task(platform, res, path, folder, header=header)
    outputs = {"retimed_task": str(yaml_path), "retimed_csv": str(csv_path)}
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
    uniform_duration = uniform.alpha * task.duration if scaled else math.nan
    return TimeOptimalRun(
        res, path, runtime, uniform, uniform_duration, ref, profile, perr, check, cerr, n_check, outputs
    )
