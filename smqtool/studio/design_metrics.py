"""The figures of a design beyond ``check-design``: set volumes and per-task results, one path for every command.

``compare`` and ``design sweep|optimize`` both call these functions, with the same defaults, so a
figure they share has one value and one name:

* ``sets.force.volume`` [N^3], ``sets.moment.volume`` [(N m)^3]: the inner (certified) polytope of
  the projections U_f and U_tau, from :func:`smqtool.wrenchset.polytopes.force_moment_sets.feasible_sets` with
  :data:`SET_DIRECTIONS` support directions and :data:`SET_REFINE` refinement rounds;
  ``..._outer`` the outer bound; a flat set has volume 0;
* ``tasks.<t>.certified`` (bool), ``tasks.<t>.alpha`` (the smallest uniform time scale; 0: any speed,
  inf: impossible) and ``tasks.<t>.time_optimal_s`` (the time-optimal retiming's duration at the
  grid and safety of :class:`~smqtool.studio.spec.TaskOptions`; inf: no retiming exists; None: the
  task has no path to retime, e.g. hover).

One convention for "infeasible": the documented ``inf`` (in JSON the string ``"inf"``); None only
where the figure does not exist.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from smqtool.errors import InfeasibleError, TaskError
from smqtool.limits import DEFAULT_DIRECTIONS
from smqtool.model.platform import Platform
from smqtool.studio.spec import TaskOptions
from smqtool.trajectory import Task
from smqtool.trajectory.certify import certify
from smqtool.trajectory.time_scaling import time_scale

if TYPE_CHECKING:
    from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets

__all__ = ["SET_DIRECTIONS", "SET_REFINE", "metric_sets", "set_volumes", "task_value"]

#: Support directions per set, and refinement rounds, of the set volumes (compare and sweeps).
SET_DIRECTIONS = DEFAULT_DIRECTIONS
SET_REFINE = 4

Value = float | bool | int | None


def metric_sets(platform: Platform, directions: int = SET_DIRECTIONS) -> FeasibleSets:
    """The feasible force and moment sets the volumes are measured on."""
    from smqtool.wrenchset.polytopes.force_moment_sets import (
        feasible_sets,  # cvxpy (heavy): only when volumes are asked for
    )

    return feasible_sets(platform, directions=directions, refine=SET_REFINE)


def set_volumes(sets: FeasibleSets) -> dict[str, float]:
    """``sets.<block>.volume`` and ``sets.<block>.volume_outer`` (0 for a flat set)."""
    out: dict[str, float] = {}
    for block in ("force", "moment"):
        s = sets.set(block)
        solid = s.dimension == 3
        out[f"sets.{block}.volume"] = float(s.inner.measure) if solid else 0.0
        out[f"sets.{block}.volume_outer"] = float(s.outer.measure) if solid else 0.0
    return out


def task_value(platform: Platform, task: Task, quantity: str, opt: TaskOptions) -> Value:
    """``certified``, ``alpha`` or ``time_optimal_s`` of one task on one design (module docstring)."""
    if quantity == "certified":
        return bool(certify(platform, task, rate=opt.rate_hz).certified)
    if quantity == "alpha":
        return float(time_scale(platform, task, rate=opt.rate_hz).alpha)
    # cvxpy (through the time-optimal solver) is a heavy import: only when a time_optimal_s metric is asked for
    from smqtool.trajectory.topp.path_dynamics import geometric_path
    from smqtool.trajectory.topp.reachability import ToppLimits, time_optimal

    try:
        path = geometric_path(task)
    except TaskError:
        return None  # nothing moves: no path to retime
    try:
        return float(time_optimal(platform, path, opt.grid, ToppLimits(safety=opt.safety), mvc=False).duration)
    except InfeasibleError:
        return math.inf
