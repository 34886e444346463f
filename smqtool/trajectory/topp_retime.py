"""Turn a time-optimal speed profile into a timed, sampled task (CSV + YAML) that every command accepts.

The profile of :func:`smqtool.trajectory.topp.time_optimal` has constant
s_ddot on each grid interval, so s(t) is piecewise quadratic and exact. The
retimed task samples it at ``substeps * N + 1`` equally spaced times (N grid
intervals), evaluates the geometric path there, and writes a
``sampled`` task (:mod:`smqtool.trajectory.sampled`): CSV columns
``t, north, east, down`` [s, m] (plus ``yaw_deg, pitch_deg, roll_deg`` when the
attitude changes along the path) and a YAML task file pointing at it. Loading
it fits the interpolating quintic spline of the sampled-trajectory format, so
the certificate of the retimed task (at a finer sampling) also checks what the
spline makes of the profile between grid points, where the bang-bang jumps
of s_ddot are smoothed. Where the path's own curvature jumps (the
rectangle's arc junctions) the tracked point's acceleration jumps at any
timing, and the interpolating quintic spline overshoots there by a few per
cent of the jump (Gibbs-like ringing, independent of the sample spacing):
the safety margin has to cover it (see the README). Uniform time spacing
rang less than samples placed per grid interval in our trials.

Differences to the paper: none (the paper has no retiming along the path).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from smqtool._atomic import atomic_path, write_text_atomic
from smqtool.design.task_loader import AttitudeSpec, SampledSpec
from smqtool.design.task_writer import dump_task
from smqtool.errors import TaskError
from smqtool.model.platform import Platform
from smqtool.trajectory.inverse_dynamics import bar_alignment
from smqtool.trajectory.path_dynamics import GeometricPath
from smqtool.trajectory.task import Task, build_task
from smqtool.trajectory.topp import ToppResult

FloatArray = NDArray[np.float64]

__all__ = [
    "ProfileCheck",
    "RetimedSamples",
    "check_profile",
    "retimed_samples",
    "uniform_profile",
    "write_retimed_task",
]

#: CSV rows per grid interval (on average: the rows are uniform in time).
DEFAULT_SUBSTEPS = 16


@dataclass(frozen=True)
class RetimedSamples:
    """The retimed motion sampled in time.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Times [s], strictly increasing, from 0 to the duration.
    s : ndarray, shape (m,)
        Path parameter s(t).
    position : ndarray, shape (m, 3)
        Tracked point, F_W (NED) [m].
    ypr : ndarray, shape (m, 3)
        ZYX angles [rad].
    angles_vary : bool
        Whether the attitude changes along the path (then the CSV carries the angles).
    """

    t: FloatArray
    s: FloatArray
    position: FloatArray
    ypr: FloatArray
    angles_vary: bool


def retimed_samples(result: ToppResult, path: GeometricPath, substeps: int = DEFAULT_SUBSTEPS) -> RetimedSamples:
    """Sample the retimed motion at ``substeps * N + 1`` uniform times (N grid intervals)."""
    if substeps < 1:
        raise ValueError("substeps must be >= 1")
    t = np.linspace(0.0, result.duration, substeps * (result.s.size - 1) + 1)
    s, _, _ = result.at_times(t)
    s[-1] = 1.0
    P = path.evaluate(s)
    vary = bool(np.ptp(P.ypr, axis=0).max() > 1e-12)
    return RetimedSamples(t, s, P.position, P.ypr, vary)


def _csv_text(smp: RetimedSamples, header: str) -> str:
    cols = ["t", "north", "east", "down"] + (["yaw_deg", "pitch_deg", "roll_deg"] if smp.angles_vary else [])
    lines = [f"# {ln}" for ln in header.splitlines()] + [",".join(cols)]
    for k in range(smp.t.size):
        row = [smp.t[k], *smp.position[k]]
        if smp.angles_vary:
            row += [math.degrees(a) for a in smp.ypr[k]]
        lines.append(",".join(f"{v:.15g}" for v in row))
    return "\n".join(lines) + "\n"


def write_retimed_task(
    platform: Platform,
    result: ToppResult,
    path: GeometricPath,
    folder: Path,
    substeps: int = DEFAULT_SUBSTEPS,
    header: str = "",
) -> tuple[Path, Path, Task]:
    """Write ``<task>-time-optimal.csv`` and ``<task>-time-optimal.yaml`` into ``folder``; both or none.

    Returns
    -------
    yaml_path, csv_path : Path
    task : Task
        The written task, loaded back (built from the spec written).

    Raises
    ------
    TaskError
        A rank-5 pointing task whose bar is not along N^o and whose attitude
        changes along the path (the CSV angles cannot express its R_d).
    """
    task = path.task
    spec = task.spec
    smp = retimed_samples(result, path, substeps)
    if smp.angles_vary and spec.attitude.pointing and not np.allclose(bar_alignment(platform), np.eye(3), atol=1e-9):
        raise TaskError(
            spec.source, "attitude.pointing", "cannot write a changing pointing attitude of a bar off N^o as CSV angles"
        )
    name = f"{spec.name}-time-optimal"
    csv_path = (folder / f"{name}.csv").resolve()
    yaml_path = folder / f"{name}.yaml"
    attitude = AttitudeSpec(np.zeros(3), given=False) if smp.angles_vary else spec.attitude
    new = replace(
        spec,
        name=name,
        description=f"{spec.name} retimed time-optimally ({result.duration:.4f} s)",
        attitude=attitude,
        trajectory=SampledSpec(csv_path),
        source=str(yaml_path),
    )
    write_text_atomic(csv_path, _csv_text(smp, header))
    try:
        with atomic_path(yaml_path) as tmp:
            tmp.write_text(dump_task(new, header=header), encoding="utf-8")
        retimed = build_task(new)
    except BaseException:
        csv_path.unlink(missing_ok=True)
        yaml_path.unlink(missing_ok=True)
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
    from smqtool.allocation.batch import allocate_batch
    from smqtool.trajectory.path_dynamics import path_dynamics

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
    from smqtool.design.task_loader import WaypointsSpec
    from smqtool.trajectory.primitives import Timing, smoothstep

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
