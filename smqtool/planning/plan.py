"""``smqtool plan``: a certified, time-optimised trajectory through a route's waypoints (docs/planning.md).

1. checks that the route can be flown at all (each tolerance ball meets the corridor, each
   waypoint attitude can be held at rest in the shrunk sets): else :class:`InfeasibleError`;
2. shapes a B-spline path by the point-mass minimum-time SOCP
   (:mod:`~smqtool.planning.spline_path`) for a few segment allocations (the outer
   optimisation over the legs' time shares and the number of segments, :func:`_search`) and keeps
   the one with the shortest retimed duration (the best two by point-mass duration retimed exactly
   on a grid a quarter as fine);
3. retimes it exactly on the full grid (:func:`~smqtool.trajectory.topp.reachability.time_optimal`: full 6-D wrench,
   exact cones, the route's safety and speed limit);
4. writes the task, certifies it densely and repairs it where needed (:mod:`~smqtool.planning.repair`);
5. measures the passes and the corridor densely, the baseline and the lower bound.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import DesignError, InfeasibleError, SolverError, TaskError
from smqtool.model.platform import Platform
from smqtool.planning.baseline import Baseline, baseline
from smqtool.planning.bounds import lower_bound
from smqtool.planning.capability import guaranteed_acceleration, shrunk
from smqtool.planning.checks import pass_check, passes_ok, static_check
from smqtool.planning.free_attitude import CANDIDATES as FREE_CANDIDATES
from smqtool.planning.free_attitude import tilted_controls
from smqtool.planning.repair import RATE, Repaired, certify_and_repair
from smqtool.planning.result import PassCheck, PlanResult, PlanStatus
from smqtool.planning.route import RouteSpec
from smqtool.planning.spline_path import SplinePath, shortest_time_path
from smqtool.planning.task_files import base_task, planned_names
from smqtool.robust.spec import Uncertainty
from smqtool.robust.time_optimal import robust_time_optimal
from smqtool.robust.uncertainty_file import check_against
from smqtool.robust.vertices import degraded
from smqtool.trajectory.tasks.task import Task, load_task
from smqtool.trajectory.topp.path_dynamics import geometric_path
from smqtool.trajectory.topp.reachability import ToppLimits, ToppResult, time_optimal

FloatArray = NDArray[np.float64]

__all__ = [
    "check_supported",
    "EXACT_CANDIDATES",
    "EXPONENTS",
    "SEGMENTS_PER_LEG",
    "plan_route",
    "retime",
    "spline_grid",
]

#: Time share of leg k proportional to (its rest-to-rest time)^p, for these p (the outer search).
EXPONENTS = (0.5, 1.0, 1.5)
#: Average B-spline segments per leg (the outer search).
SEGMENTS_PER_LEG = (8, 11, 14, 18)
#: Halvings of the retiming grid next to the path's rests (:func:`spline_grid`).
HALVINGS = 6
#: Most B-spline segments of an allocation beyond the first (coarser) ones.
MAX_SEGMENTS = 100
#: Candidates (shortest point-mass durations) retimed exactly on the coarse grid.
EXACT_CANDIDATES = 3


@dataclass(frozen=True)
class _Candidate:
    path: SplinePath
    base: Task
    topp: ToppResult


def _allocation(route: RouteSpec, a: float, p: float, per_leg: int) -> NDArray[np.int64]:
    """Segments per leg: ``per_leg`` on average, shared by (rest-to-rest time of the leg)^p, at least 3."""
    L = np.linalg.norm(np.diff(route.positions, axis=0), axis=1)
    w = (2.0 * np.sqrt(L / a)) ** p
    total = per_leg * L.size
    return np.asarray(np.maximum(3, np.round(total * w / w.sum())), dtype=np.int64)


def _search(
    platform: Platform, route: RouteSpec, a: float, folder: Path, header: str, uncertainty: Uncertainty | None
) -> tuple[_Candidate, int, int]:
    """The outer optimisation: segment allocations screened by the point-mass duration, decided by the exact retiming.

    Every allocation of :data:`EXPONENTS` x :data:`SEGMENTS_PER_LEG` (up to :data:`MAX_SEGMENTS` segments
    once some are shaped) gets its point-mass path
    (bisection on h); the :data:`EXACT_CANDIDATES` shortest are retimed exactly on the coarse grid
    and the fastest is kept. Returns it, the SOCPs solved and the number of candidate paths shaped.
    """
    legs = float(np.linalg.norm(np.diff(route.positions, axis=0), axis=1).max())
    paths: dict[tuple[int, ...], SplinePath] = {}
    solves = 0
    for per_leg in SEGMENTS_PER_LEG:
        if paths and per_leg * (len(route.points) - 1) > MAX_SEGMENTS:
            break  # long routes: the finer allocations cost more than they gain
        for p in EXPONENTS:
            seg = _allocation(route, a, p, per_leg)
            if tuple(seg) in paths:
                continue
            path = shortest_time_path(route, seg, a, 2.0 * math.sqrt(legs / a) / seg.max())
            paths[tuple(seg)] = path
            solves += path.solves
    ranked = sorted(paths.values(), key=lambda q: q.point_mass_duration)[:EXACT_CANDIDATES]
    best: _Candidate | None = None
    for path in ranked:
        base = base_task(route, path, folder, header)
        res = _retime(platform, route, path, base, True, uncertainty)
        solves += res.solves
        if best is None or res.duration < best.topp.duration:
            best = _Candidate(path, base, res)
    assert best is not None
    return best, solves, len(paths)


def _grid(route: RouteSpec, coarse: bool = False) -> int:
    """Retiming grid intervals: 30 per leg, at least 200 (candidates are compared on a quarter of it)."""
    n = int(max(200, 30 * (len(route.points) - 1)))
    return max(50, n // 4) if coarse else n


def spline_grid(n: int, rests: FloatArray) -> FloatArray:
    """``n`` uniform intervals on [0, 1], refined geometrically (HALVINGS halvings) next to each point of ``rests``.

    At the ends and stops of the B-spline path p'(u) = 0 (rest is built into the path), so the speed
    s_dot need not vanish there; but the retiming starts and ends with s_dot = 0 and constant s_ddot on the
    first interval, which makes that interval slow (2 % of the rectangle's duration on 200 uniform
    intervals). Halving the intervals next to these points HALVINGS times makes the loss negligible
    (should a stage there defeat the solver, the caller retimes on the uniform grid).
    """
    base = np.linspace(0.0, 1.0, n + 1)
    steps = (1.0 / n) * 2.0 ** -np.arange(1, 1 + HALVINGS)
    extra = np.concatenate([r + sgn * steps for r in rests for sgn in (-1.0, 1.0)]) if rests.size else np.zeros(0)
    return np.asarray(np.union1d(base, extra[(extra > 0.0) & (extra < 1.0)]), dtype=float)


def retime(
    platform: Platform, route: RouteSpec, task: Task, grid: int | FloatArray, uncertainty: Uncertainty | None = None
) -> ToppResult:
    """The exact time-optimal profile of ``task``'s path at the route's safety and speed limit.

    With ``uncertainty``: the robust one (feasible at every vertex of the set,
    :func:`~smqtool.robust.time_optimal.robust_time_optimal`; on a uniform grid of as many intervals).
    """
    lim = ToppLimits(safety=route.limits.safety, max_speed=route.limits.max_speed)
    if uncertainty is not None:  # its grid is an interval count (typed int): no refinement at the rests
        n = grid if isinstance(grid, int) else int(np.asarray(grid).size - 1)
        return robust_time_optimal(platform, task, uncertainty, n, lim).result
    return time_optimal(platform, geometric_path(task), grid, lim, mvc=False)


def _retime(
    platform: Platform, route: RouteSpec, path: SplinePath, base: Task, coarse: bool, uncertainty: Uncertainty | None
) -> ToppResult:
    u = path.knots_at_points
    rests = np.array([0.0, 1.0, *(u[k] for k, p in enumerate(route.points) if p.stop)])
    n = _grid(route, coarse)
    try:
        try:
            return retime(platform, route, base, spline_grid(n, rests), uncertainty)
        except SolverError:  # a stage of the refined grid next to a rest (p' -> 0) the solver could not take
            return retime(platform, route, base, n, uncertainty)
    except InfeasibleError as exc:
        raise InfeasibleError(f"route {route.name}: {exc}") from None


def _prefer_stops(
    platform: Platform,
    route: RouteSpec,
    line: Baseline,
    rep: Repaired,
    folder: Path,
    header: str,
    uncertainty: Uncertainty | None,
) -> tuple[Repaired, bool]:
    """The baseline's straight legs with their stops, when they are faster than the spline and pass every check.

    Written and certified in a folder of its own first; when it wins (certified, within the corridor,
    faster than ``rep``) its files replace the spline's (the same names, so the relative paths hold) and
    the control-point CSV is removed; otherwise ``rep`` is kept as it is. Returns the one kept and whether
    it is the baseline's.
    """
    names = planned_names(route, folder)
    with tempfile.TemporaryDirectory(dir=folder, prefix=".plan-") as tmp:
        alt = certify_and_repair(platform, route, line.task, (line.profile.s, line.profile.sdot), Path(tmp), header,
                                 uncertainty)  # fmt: skip
        robust_ok = alt.robust is None or alt.robust.certified
        ok = alt.certification.certified and robust_ok and passes_ok(route, pass_check(route, alt.task, RATE))
        if not (ok and alt.task.duration < rep.task.duration):
            return rep, False
        for key in ("task", "profile", "base"):
            os.replace(Path(tmp) / names[key].name, names[key])
    names["control"].unlink(missing_ok=True)
    return replace(alt, task=load_task(names["task"])), True


def _tilt(
    platform: Platform,
    route: RouteSpec,
    path: SplinePath,
    base: Task,
    level: ToppResult,
    where: tuple[Path, str],
    uncertainty: Uncertainty | None,
) -> tuple[Task, ToppResult, int]:
    """``attitude: free``: the tilted candidates of :mod:`~smqtool.planning.free_attitude`, retimed exactly.

    Returns the base task and profile kept (level when no tilt is faster) and the SOCPs solved.
    """
    folder, header = where
    solves, best = 0, None
    for kappa, width in FREE_CANDIDATES:
        control = tilted_controls(path, base, level, platform.gravity, kappa, width)
        try:
            res = _retime(platform, route, path, base_task(route, path, folder, header, control), True, uncertainty)
        except InfeasibleError:
            continue
        solves += res.solves
        if best is None or res.duration < best[1].duration:
            best = (control, res)
    if best is None:
        return base_task(route, path, folder, header), level, solves
    tilted = base_task(route, path, folder, header, best[0])
    final = _retime(platform, route, path, tilted, False, uncertainty)
    solves += final.solves
    if final.duration < level.duration:
        return tilted, final, solves
    return base_task(route, path, folder, header), level, solves


def _flyable(platform: Platform, route: RouteSpec, uncertainty: Uncertainty | None) -> float:
    """Refuse what cannot be planned or flown (step 1); the guaranteed point-mass acceleration [m/s^2]."""
    check_supported(platform, route, uncertainty)
    _check_corridor(route)
    S = route.limits.safety
    reduced = platform if uncertainty is None else degraded(platform, uncertainty)
    static_check(platform, route, shrunk(reduced, S))
    return guaranteed_acceleration(reduced, S, np.array([p.ypr for p in route.points]))


def _check_corridor(route: RouteSpec) -> None:
    for k, p in enumerate(route.points):
        v = float(route.corridor_violation(p.position)[0])
        if v > p.tolerance:
            raise InfeasibleError(
                f"route {route.name}: points[{k}] at {p.position.tolist()} is outside the corridor "
                f"(by {v:.3g} m, more than its tolerance {p.tolerance:g} m): no trajectory can pass it"
            )


def check_supported(platform: Platform, route: RouteSpec, uncertainty: Uncertainty | None = None) -> None:
    """Refuse, before any work or output, what ``plan`` cannot be asked for.

    Raises
    ------
    TaskError
        A tool-tip route on a design without a tool tip.
    DesignError
        A design of rank < 6, or an uncertainty set that does not fit the design.
    """
    if route.point == "tool-tip" and platform.tool_tip is None:
        raise TaskError(route.source, "point", f"tool-tip, but design {platform.name} has no tool_tip")
    if platform.actuation.rank < 6:
        raise DesignError(
            platform.source or platform.name,
            "",
            f"plan needs a rank-6 design; {platform.name} has rank {platform.actuation.rank} "
            "(S2Q designs: plan position and pointing with a task and certify-trajectory instead)",
        )
    if uncertainty is not None:
        check_against(uncertainty, platform)


def plan_route(
    platform: Platform, route: RouteSpec, folder: Path, uncertainty: Uncertainty | None = None, compare: bool = True
) -> PlanResult:
    """Plan, write and certify a trajectory for ``route`` on ``platform`` into ``folder`` (module docstring).

    With ``uncertainty`` the retimings (plan and baseline) are robust (every vertex of the set, degraded
    sectors) and the written task must also certify robustly (:func:`~smqtool.robust.certify.robust_certify`);
    no lower bound is derived then. ``compare=False`` skips the baseline and the lower bound (None).

    Raises
    ------
    InfeasibleError
        No trajectory can fly the route (a waypoint outside the corridor, an attitude no cone can
        hold, no path or retiming exists); the message says why.
    TaskError, DesignError
        ``attitude: free`` (not implemented), a rank-5 design.
    """
    t0, c0 = time.perf_counter(), time.process_time()
    a = _flyable(platform, route, uncertainty)
    S = route.limits.safety
    ypr = np.array([p.ypr for p in route.points])
    created = [p for p in (folder, *folder.parents) if not p.exists()]
    folder.mkdir(parents=True, exist_ok=True)
    names = planned_names(route, folder)
    header = f"Route {route.name} planned by smqtool plan for design {platform.name} (safety {S:g})"
    try:
        best, solves, iterations = _search(platform, route, a, folder, header, uncertainty)
        base = base_task(route, best.path, folder, header)
        final = _retime(platform, route, best.path, base, False, uncertainty)
        solves += final.solves
        if route.attitude == "free":
            base, final, n_free = _tilt(platform, route, best.path, base, final, (folder, header), uncertainty)
            solves += n_free
        rep = certify_and_repair(platform, route, base, (final.s, final.sdot), folder, header, uncertainty)
        line = baseline(platform, route, _grid(route), uncertainty) if compare else None
        kind = "spline"
        if line is not None and line.duration < rep.task.duration:
            rep, used = _prefer_stops(platform, route, line, rep, folder, header, uncertainty)
            kind = "waypoints" if used else kind
    except BaseException:
        for f in names.values():
            f.unlink(missing_ok=True)
        for d in created:  # the folders this call made (innermost first), when left empty
            if d.is_dir() and not any(d.iterdir()):
                d.rmdir()
        raise
    solve_time, cpu = time.perf_counter() - t0, time.process_time() - c0
    passes = pass_check(route, rep.task, RATE)
    lb = None
    if compare and uncertainty is None and (route.point == "com" or route.attitude == "level"):
        lb = lower_bound(platform, route, ypr[0] if route.attitude == "level" else None)
    robust_ok = rep.robust is None or rep.robust.certified
    ok = rep.certification.certified and robust_ok and passes_ok(route, passes)
    reason = "certified" if ok else _why_not(rep.certification.certified and robust_ok, passes, route)
    return PlanResult(
        status=PlanStatus.CERTIFIED if ok else PlanStatus.NOT_CERTIFIED,
        reason=reason,
        route=route.name,
        design=platform.name,
        task=rep.task,
        task_file=str(names["task"]),
        certification=rep.certification,
        duration=rep.task.duration,
        solve_time=solve_time,
        cpu_time=cpu,
        baseline=None if line is None else line.duration,
        path_kind=kind,
        point_mass_duration=best.path.point_mass_duration,
        lower_bound=lb,
        iterations=iterations,
        socp_solves=solves,
        repair_rounds=rep.local_rounds,
        repair_alpha=rep.alpha,
        passes=passes,
        safety=S,
        guaranteed_acceleration=a,
        outputs={k: str(v) for k, v in names.items()},
        robust=rep.robust,
    )


def _why_not(certified: bool, passes: PassCheck, route: RouteSpec) -> str:
    if not certified:
        return "the planned task is not certified (robustly, with --uncertainty), even after its repair"
    return "the planned task misses a waypoint's tolerance or leaves the corridor (dense check)"
