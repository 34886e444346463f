"""Checks of a route and of a planned task: attitudes that can be held, passes and corridor sampled densely."""

from __future__ import annotations

import math

import numpy as np

from smqtool.allocation.batch import allocate_batch
from smqtool.errors import InfeasibleError
from smqtool.geometry.so3 import rot_from_ypr
from smqtool.model.platform import Platform
from smqtool.planning.result import PassCheck
from smqtool.planning.route import RouteSpec
from smqtool.trajectory.tasks.task import Task

__all__ = ["DENSE_FACTOR", "pass_check", "passes_ok", "static_check"]

#: The geometric check samples at this many times the certification rate.
DENSE_FACTOR = 10
#: Slack of the pass and corridor checks [m] (round-off only).
_EPS = 1e-9


def static_check(platform: Platform, route: RouteSpec, reduced: Platform) -> None:
    """Every waypoint attitude can be held at rest in the shrunk sets ``reduced``, else InfeasibleError naming it."""
    g, m = platform.gravity, platform.mbar
    for k, p in enumerate(route.points):
        R = rot_from_ypr(*p.ypr)
        U = np.concatenate([-m * g * R[2, :], np.zeros(3)])[None, :]
        if not bool(allocate_batch(reduced, U).feasible[0]):
            angles = ", ".join(
                f"{n} {math.degrees(x):g} deg" for n, x in zip(("yaw", "pitch", "roll"), p.ypr, strict=True)
            )
            raise InfeasibleError(
                f"route {route.name}: points[{k}] asks for {angles}, which no allocation can hold even at rest "
                f"(its static wrench G(R) is outside the feasible set with safety {route.limits.safety:g}: "
                "the joint cones cannot tilt that far)"
            )


def pass_check(route: RouteSpec, task: Task, rate: float) -> PassCheck:
    """Closest approach to each waypoint and the corridor, sampled at DENSE_FACTOR x ``rate`` [Hz]."""
    n = int(math.ceil(task.duration * rate * DENSE_FACTOR)) + 1
    t = np.linspace(task.start, task.start + task.duration, n)
    k = task.kinematics(t)
    d = np.linalg.norm(k.position[:, None, :] - route.positions[None, :, :], axis=2)
    # the route starts at the first point and ends at the last; interior waypoint j is looked for
    # after the closest approach to waypoint j-1 (in order)
    idx, lo = [0], 0
    for j in range(1, route.positions.shape[0] - 1):
        i = lo + int(np.argmin(d[lo:, j]))
        idx.append(i)
        lo = i
    idx.append(n - 1)
    ii = np.asarray(idx)
    speed = np.linalg.norm(k.velocity[ii], axis=1)
    cv = float(route.corridor_violation(k.position).max()) if route.corridor else -math.inf
    return PassCheck(d[ii, np.arange(ii.size)], t[ii], speed, cv, n)


def passes_ok(route: RouteSpec, check: PassCheck) -> bool:
    """Every waypoint within its tolerance and the corridor never left."""
    return bool(np.all(check.distance <= route.tolerances + 1e-6) and check.corridor_violation <= _EPS)
