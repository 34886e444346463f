"""Turn a time-optimal speed profile into a task file (YAML + profile CSV) that every command accepts.

The profile of :func:`smqtool.trajectory.topp.reachability.time_optimal` has constant
s_ddot on each grid interval, so s(t) is piecewise quadratic and exact. The
retimed task is written as ``primitive: profile`` (:mod:`smqtool.trajectory.tasks.profile`):
a CSV of the grid ``s, sdot`` and a YAML task that points at it and at the base
task whose geometric path is retimed. Loading it evaluates the exact motion
(no spline), so the certificate of the retimed task at any sampling checks the
profile itself.

Differences to the paper: none (the paper has no retiming along the path).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from smqtool._atomic import write_text_atomic
from smqtool.allocation.batch import allocate_batch
from smqtool.model.platform import Platform
from smqtool.trajectory.tasks.primitives import Timing, smoothstep
from smqtool.trajectory.tasks.profile import profile_csv_text
from smqtool.trajectory.tasks.spec import ProfileSpec, WaypointsSpec
from smqtool.trajectory.tasks.task import Task, load_task
from smqtool.trajectory.tasks.writer import write_task
from smqtool.trajectory.topp.path_dynamics import GeometricPath, path_dynamics
from smqtool.trajectory.topp.reachability import ToppResult

FloatArray = NDArray[np.float64]

__all__ = [
    "ProfileCheck",
    "check_profile",
    "uniform_profile",
    "write_retimed_task",
]


def write_retimed_task(
    platform: Platform,
    result: ToppResult,
    path: GeometricPath,
    folder: Path,
    header: str = "",
    suffix: str = "time-optimal",
) -> tuple[Path, Path, Task]:
    """Write ``<task>-<suffix>.csv`` (profile) and ``<task>-<suffix>.yaml`` into ``folder``; all or none.

    The YAML refers to the profile and to a copy of the base task (``<task>-time-optimal-base.yaml``,
    written beside it with what it needs) by relative paths, so the folder can be moved
    (:func:`~smqtool.trajectory.tasks.writer.write_task`).

    Returns
    -------
    yaml_path, csv_path : Path
    task : Task
        The written task, loaded back from the file.
    """
    task = path.task
    spec = task.spec
    name = f"{spec.name}-{suffix}"
    csv_path = (folder / f"{name}.csv").resolve()
    yaml_path = folder / f"{name}.yaml"
    # The task is the base path with the exact profile (primitive: profile), not a spline through
    # samples: splines overshoot where the time-optimal acceleration jumps.
    new = replace(
        spec,
        name=name,
        description=f"{spec.name} retimed time-optimally ({result.duration:.4f} s)"
        + ("" if suffix == "time-optimal" else f" ({suffix})"),
        trajectory=ProfileSpec(base=spec, base_file=Path(spec.source).resolve(), profile_csv=csv_path),
        source=str(yaml_path),
    )
    write_text_atomic(csv_path, profile_csv_text(result.s, result.sdot, header))
    written: list[Path] = [csv_path]
    try:
        written += write_task(new, yaml_path, header)
        retimed = load_task(yaml_path)  # what was written, read back as any command would
    except BaseException:
        for f in written + [yaml_path]:
            f.unlink(missing_ok=True)
        raise
    return yaml_path, csv_path, retimed


@dataclass(frozen=True)
class ProfileCheck:
    """Feasibility of the exact retimed profile between grid points (no spline involved).

    Attributes
    ----------
    samples : int
        Uniform sample times over the duration.
    infeasible : int
        Samples whose wrench a(s) s_ddot + b(s) s_dot^2 + c(s) (exact s(t)) has no allocation
        in the unshrunk sets.
    worst_utilisation : float
        Largest utilisation over the feasible samples (1 = at a limit).
    worst_time : float
        Time of the first infeasible sample, else of the worst utilisation [s].
    """

    samples: int
    infeasible: int
    worst_utilisation: float
    worst_time: float


def check_profile(platform: Platform, result: ToppResult, path: GeometricPath, samples: int) -> ProfileCheck:
    """Allocate the exact profile's wrench at ``samples`` uniform times (batch allocator, unshrunk sets)."""
    t = np.linspace(0.0, result.duration, samples)
    s, sd, sdd = result.at_times(t)
    U = path_dynamics(platform, path, s).wrench(sd, sdd)
    a = allocate_batch(platform, U, "auto")
    feas = np.asarray(a.feasible, dtype=bool)
    use = np.maximum(a.thrust_use, a.tilt_use).max(axis=1)
    use = np.where(feas, use, -np.inf)
    bad = np.flatnonzero(~feas)
    k = int(bad[0]) if bad.size else int(np.argmax(use))
    worst = float(use[feas].max()) if feas.any() else math.inf
    return ProfileCheck(samples, int(bad.size), worst, float(t[k]))


def uniform_profile(path: GeometricPath, alpha: float, samples: int = 400) -> tuple[FloatArray, FloatArray]:
    """s and s_dot [1/s] of the task uniformly time-scaled by ``alpha``, in the path's parameter (for the plot).

    The task as given flies s(t) (its timing law for arc-length paths, the
    minimum-jerk sigma per segment for waypoints, t/T otherwise); scaled by
    alpha, s_dot(s) is divided by alpha. Holds (no motion) are left out.
    """
    task = path.task
    tr = task.spec.trajectory
    t = np.linspace(0.0, task.duration, samples)
    if path.parameter == "arc-length":
        f, fd, _, _ = Timing(tr.timing, task.duration)(t)  # type: ignore[union-attr]
        return f, fd / alpha
    if path.parameter == "segments" and isinstance(tr, WaypointsSpec):
        knots = np.concatenate([[0.0], path.breaks, [1.0]])
        durations = [w.duration for w, ln in zip(tr.points[1:], _moving(tr), strict=True) if ln]
        ss, sd = [], []
        for k, T in enumerate(durations):
            u = np.linspace(0.0, 1.0, max(samples // len(durations), 3))
            h = knots[k + 1] - knots[k]
            ss.append(knots[k] + h * smoothstep(u))
            sd.append(h * smoothstep(u, 1) / (T * alpha))
        return np.concatenate(ss), np.concatenate(sd)
    return t / task.duration, np.full(samples, 1.0 / (task.duration * alpha))


def _moving(tr: object) -> list[bool]:
    """Per waypoint segment: does it move (position or angles)? Same test as the path builder."""
    pts = tr.points  # type: ignore[attr-defined]
    return [
        bool(np.linalg.norm(b.position - a.position) + np.linalg.norm(b.ypr - a.ypr) > 1e-12)
        for a, b in zip(pts[:-1], pts[1:], strict=True)
    ]
