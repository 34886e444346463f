"""``baseline_time_optimal_s``: the route's points as a ``waypoints`` task retimed time-optimally.

This is the best smqtool did before ``plan``: the same points (and angles) as a
``waypoints`` task, which stops at every interior waypoint, retimed by
``certify-trajectory --time-optimal`` at the same safety, speed limit and grid (with an
uncertainty set: the robust retiming of ``--time-optimal --uncertainty``). With a body-rate limit,
which the retiming does not know, the profile is slowed down uniformly (every speed divided by
alpha, which keeps it feasible: U = c + (a u + b x) / alpha^2 lies between two feasible wrenches)
until its peak rate at the grid points meets the limit; on a waypoints path the rate is largest
mid-segment, not at a corner, so the grid points see it to within a grid interval.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smqtool.errors import InfeasibleError
from smqtool.model.platform import Platform
from smqtool.planning.route import RouteSpec
from smqtool.robust.spec import Uncertainty
from smqtool.robust.time_optimal import robust_time_optimal
from smqtool.trajectory.inverse_dynamics import attitude_kinematics
from smqtool.trajectory.tasks.spec import AttitudeSpec, TaskSpec, WaypointSpec, WaypointsSpec
from smqtool.trajectory.tasks.task import Task, build_task
from smqtool.trajectory.topp.path_dynamics import geometric_path
from smqtool.trajectory.topp.reachability import ToppLimits, ToppResult, time_optimal

__all__ = ["Baseline", "baseline", "baseline_duration", "baseline_task"]


def baseline_task(route: RouteSpec) -> Task:
    """The ``waypoints`` task through the route's points (1 s per segment; its timing is retimed anyway)."""
    pts = tuple(WaypointSpec(p.position, p.ypr, 0.0 if k == 0 else 1.0) for k, p in enumerate(route.points))
    spec = TaskSpec(
        name=f"{route.name}-waypoints",
        description=f"the points of route {route.name} as a waypoints task",
        point=route.point,
        attitude=AttitudeSpec(np.zeros(3), given=False),
        trajectory=WaypointsSpec(pts),
        external_wrench=None,
        source=route.source,
    )
    return build_task(spec)


@dataclass(frozen=True)
class Baseline:
    """The baseline: its task, its exact profile and its duration [s] (rate-limited, see the module docstring)."""

    task: Task
    profile: ToppResult
    duration: float


def baseline(
    platform: Platform, route: RouteSpec, grid: int, uncertainty: Uncertainty | None = None
) -> Baseline | None:
    """The time-optimal (robust, with ``uncertainty``) retiming of :func:`baseline_task`; None when none exists."""
    lim = ToppLimits(safety=route.limits.safety, max_speed=route.limits.max_speed)
    task = baseline_task(route)
    try:
        if uncertainty is not None:
            res = robust_time_optimal(platform, task, uncertainty, grid, lim).result
        else:
            res = time_optimal(platform, geometric_path(task), grid, lim, mvc=False)
    except InfeasibleError:
        return None
    limit = route.limits.max_angular_rate
    if limit is None:
        return Baseline(task, res, res.duration)
    # the retiming knows no rate limit: slow the profile down uniformly until its peak body rate meets it
    P = geometric_path(task).evaluate(res.s)
    _, w1, _ = attitude_kinematics(P.ypr, P.ypr_d1, P.ypr_d2)
    peak = float(np.max(np.linalg.norm(w1, axis=1) * res.sdot))
    return Baseline(task, res, res.duration * max(1.0, peak / limit))


def baseline_duration(
    platform: Platform, route: RouteSpec, grid: int, uncertainty: Uncertainty | None = None
) -> float | None:
    """Duration [s] of :func:`baseline`; None when no retiming exists."""
    b = baseline(platform, route, grid, uncertainty)
    return None if b is None else b.duration
