"""The planned task on disk: a B-spline base task plus a time-optimal speed profile (``primitive: profile``).

Files written into the output folder (relative paths inside, so the folder can be moved):
``<route>-planned.yaml`` (the task), ``<route>-planned.csv`` (the profile ``s, sdot``),
``<route>-planned-base.yaml`` (the B-spline path, ``primitive: bspline``) and
``<route>-planned-base.csv`` (its control points).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from smqtool._atomic import write_text_atomic
from smqtool.planning.route import RouteSpec
from smqtool.planning.spline_path import SplinePath
from smqtool.trajectory.tasks.bspline import control_csv_text
from smqtool.trajectory.tasks.profile import profile_csv_text
from smqtool.trajectory.tasks.spec import (
    AttitudeKey,
    AttitudeSpec,
    BSplineSpec,
    ProfileSpec,
    TaskSpec,
    TimingSpec,
)
from smqtool.trajectory.tasks.task import Task, build_task, load_task
from smqtool.trajectory.tasks.writer import write_task

FloatArray = NDArray[np.float64]

__all__ = ["base_task", "planned_names", "write_planned"]


def planned_names(route: RouteSpec, folder: Path) -> dict[str, Path]:
    """The files :func:`write_planned` writes: ``task``, ``profile``, ``base``, ``control``."""
    stem = f"{route.name}-planned"
    return {
        "task": folder / f"{stem}.yaml",
        "profile": folder / f"{stem}.csv",
        "base": folder / f"{stem}-base.yaml",
        "control": folder / f"{stem}-base.csv",
    }


def base_task(route: RouteSpec, path: SplinePath, folder: Path, header: str, control: FloatArray | None = None) -> Task:
    """Write the control points and build the B-spline base task (flown minimum-jerk over the point-mass duration).

    ``control`` (n, 6): the path's control points with angle control points [rad] (``attitude: free``);
    default the path's own (n, 3).
    """
    names = planned_names(route, folder)
    write_text_atomic(names["control"], control_csv_text(path.control if control is None else control, header))
    keys: tuple[AttitudeKey, ...] = ()
    if route.attitude == "waypoints":
        u = path.knots_at_points
        keys = tuple(AttitudeKey(float(uk), p.ypr.copy()) for uk, p in zip(u, route.points, strict=True))
    dur = max(path.point_mass_duration, 1e-2)
    spec = TaskSpec(
        name=f"{route.name}-planned-base",
        description=f"B-spline path of route {route.name} (smqtool plan)",
        point=route.point,
        attitude=AttitudeSpec(np.zeros(3), given=True),
        trajectory=BSplineSpec(names["control"].resolve(), dur, TimingSpec("minimum-jerk"), keys),
        external_wrench=None,
        source=str(names["base"]),
    )
    return build_task(spec)


def write_planned(
    route: RouteSpec, base: Task, s: FloatArray, sdot: FloatArray, folder: Path, header: str, time_scale: float = 1.0
) -> Task:
    """Write the profile CSV and the task files; return the task read back from disk.

    Parameters
    ----------
    s, sdot : ndarray, shape (N+1,)
        Grid and path speeds [1/s].
    time_scale : float
        alpha of a uniform slow-down (1: none).
    """
    names = planned_names(route, folder)
    write_text_atomic(names["profile"], profile_csv_text(s, sdot, header))
    duration = float(np.sum(2 * np.diff(s) / (sdot[:-1] + sdot[1:]))) * time_scale
    spec = TaskSpec(
        name=f"{route.name}-planned",
        description=f"Route {route.name} planned by smqtool plan ({duration:.4f} s)",
        point=route.point,
        attitude=base.spec.attitude,
        trajectory=ProfileSpec(base.spec, names["base"].resolve(), names["profile"].resolve(), time_scale),
        external_wrench=None,
        source=str(names["task"]),
    )
    write_task(spec, names["task"], header)
    return load_task(names["task"])
