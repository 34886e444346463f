"""Uniform time scaling (docs/conventions.md §7): the smallest alpha for which x_d(t / alpha) certifies.

Flying the same path as x_d(t / alpha) gives, at the same path point,
U(beta) = U_static + beta U_dyn with beta = 1 / alpha^2. 𝒰 is convex and
U_static in 𝒰 (checked), so the feasible betas of a sample form an interval
[0, beta_max(t)] and the smallest certified alpha is
alpha* = max_t 1 / sqrt(beta_max(t)) = 1 / sqrt(min_t beta_max(t)). beta_max(t)
is the length of the ray from U_static(t) along U_dyn(t), so min_t beta_max is
found by certified ray shooting at the samples that can be the minimum
(:mod:`~smqtool.trajectory.beta_max`). Where rays do not apply (a ray that
fails or leaves range(B)) it falls back to geometric bisection on a global
beta, each step one batch allocation over the samples not yet known to be
feasible beyond it (samples proved feasible at some beta >= the current upper
bound are dropped); that bisection is also kept as the reference. If
U_static is infeasible somewhere, no time scale can help
(:attr:`~smqtool.trajectory.status.ScaleStatus.IMPOSSIBLE`).

At the limit (docs/conventions.md §7.3): a sample that moves (U_dyn != 0)
while its static part lies on the boundary of 𝒰, or inside it by less than
STATIC_RTOL relative, is ``impossible`` too. There beta_max(t) is 0 or
below what the allocators' tolerances resolve: a design that lifts exactly
its weight can only hover, and any lateral force costs lift it does not
have; the bisection would otherwise converge on the solvers' tolerance (on
a design that lifts exactly its weight it found alpha = 90.6, which its own
re-certification then refuted, 6 times, for 4 min of CPU). "Inside by STATIC_RTOL" is scale-free
(:func:`~smqtool.trajectory.feasibility.static_inside`).

Differences to the paper: Section III-B finds the time scale by trial; here
it is computed and then checked (alpha certifies, BELOW_FACTOR alpha does not).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import ArgumentError, SolverError
from smqtool.model.platform import Platform
from smqtool.trajectory.beta_max import min_beta_rays
from smqtool.trajectory.certify import Certification, certify
from smqtool.trajectory.feasibility import (
    STATIC_RTOL,
    actuated_wrench,
    allocate_decided,
    dense_times,
    feasible_flags,
    probe,
    static_inside,
    unactuated_flags,
    unique_rows,
)
from smqtool.trajectory.inverse_dynamics import RequiredWrench
from smqtool.trajectory.status import ScaleStatus
from smqtool.trajectory.tasks.task import Task

FloatArray = NDArray[np.float64]

__all__ = ["ALPHA_MARGIN", "BELOW_FACTOR", "METHODS", "TimeScaling", "time_scale"]

#: The time scale found is rounded up by this much (relative), off the feasibility boundary.
ALPHA_MARGIN = 1e-3
#: The time-scaling check: alpha * BELOW_FACTOR must NOT certify.
BELOW_FACTOR = 0.98
_BETA_FLOOR = 1e-12  # beta below this (alpha > 1e6) counts as "only at rest"
_BETA_CAP = 1e8  # beta above this (alpha < 1e-4) counts as "timing does not matter"
_GLOBAL_RTOL = 1e-6  # relative width of the final beta bracket (bisection)
# The bisection's geometric steps (factors of 4 from beta = 1) decide "static" at the largest power of 4
# not above _BETA_CAP and "impossible" below the smallest one not below _BETA_FLOOR; rays use the same.
_STATIC_BETA = 4.0 ** math.floor(math.log(_BETA_CAP, 4.0))
_IMPOSSIBLE_BETA = 4.0 ** math.ceil(math.log(_BETA_FLOOR, 4.0))
_NEAR = 64  # grid points around the limiting sample checked first by _certified
#: Methods for min_t beta_max: certified rays (bisection where rays do not apply), or bisection only.
METHODS = ("rays", "bisection")


@dataclass(frozen=True)
class TimeScaling:
    """Result of :func:`time_scale`.

    Attributes
    ----------
    status : ScaleStatus
        ``scaled`` (alpha found and checked), ``static`` (U_d does not change
        with timing, or stays feasible beyond a 10^4 speed-up: any speed) or
        ``impossible`` (U_static infeasible somewhere, or U_dyn points where no
        allocation reaches: no time scale can help).
    alpha : float
        Smallest certified time-scale factor (flying x_d(t / alpha)); > 1 means
        slower. 0 for ``static``, inf for ``impossible``.
    reason : str
        One sentence for people.
    limiting_time : float
        Time in the task as given [s] of the sample that fixes alpha (samples within
        1e-6 of the minimum beta_max tie; the earliest one found is reported), or of the
        first infeasible static sample for ``impossible``; -1 for ``static``.
    retimed : Task or None
        The task retimed by alpha (``scaled`` only).
    check : Certification or None
        Certification of ``retimed`` (must be certified).
    below_certified : bool or None
        Verdict for the task retimed by BELOW_FACTOR * alpha (must be False).
    """

    status: ScaleStatus
    alpha: float
    reason: str
    limiting_time: float
    retimed: Task | None = None
    check: Certification | None = None
    below_certified: bool | None = None

    @property
    def speedup(self) -> float:
        """1 / alpha: how many times faster the task could be flown (< 1: must slow down)."""
        return math.inf if self.alpha == 0 else 1.0 / self.alpha


def _certified(platform: Platform, task: Task, samples: int, solver: str, near: float | None = None) -> bool:
    """Verdict only (no explanation of infeasible samples): is every sample (and the dense grid) feasible?

    With ``near`` (a time of ``task`` [s]), the _NEAR grid points closest to it are checked first, and
    an infeasible one decides the verdict without the rest: the check of BELOW_FACTOR alpha, whose
    limiting sample is infeasible, then costs a few allocations instead of the whole grid (with 50
    quadrotors and the barrier solver, 35 s of CPU spent on infeasible wrenches). The answer is the same.
    """
    times = task.times(samples=samples)
    dense = dense_times(task, times)
    grid = times if dense is None else dense  # the dense grid contains the samples' span at >= their density
    if near is not None and grid.size > _NEAR:
        first = np.sort(np.argsort(np.abs(grid - near), kind="stable")[:_NEAR])
        if not np.all(feasible_flags(platform, actuated_wrench(platform, task, grid[first]), solver)):
            return False
    return bool(np.all(feasible_flags(platform, actuated_wrench(platform, task, grid), solver)))


class _BetaTest:
    """Feasibility of U_static + beta U_dyn at every active sample, remembering what is already proved."""

    def __init__(
        self, platform: Platform, Us: FloatArray, Ud: FloatArray, active: NDArray[np.intp], solver: str
    ) -> None:
        self.platform, self.Us, self.Ud, self.active, self.solver = platform, Us, Ud, active, solver
        self.known = np.zeros(active.size)  # largest beta verified feasible per sample
        self.limiting = int(active[0])

    def __call__(self, beta: float) -> bool:
        sel = np.flatnonzero(self.known < beta)
        if sel.size == 0:
            return True
        f = probe(self.platform, self.Us[sel] + beta * self.Ud[sel], self.solver)
        self.known[sel[f]] = beta
        if not np.all(f):
            self.limiting = int(self.active[sel[np.flatnonzero(~f)[0]]])
        return bool(np.all(f))


def _bracket(test: _BetaTest, times: FloatArray) -> tuple[float, float] | TimeScaling:
    """A bracket lo < beta* <= hi by factors of 4 from beta = 1, or the result when it leaves the range."""
    lo, hi, beta = 0.0, math.inf, 1.0
    if test(beta):
        lo = beta
        while hi == math.inf:
            beta *= 4.0
            if beta > _BETA_CAP:
                return _static(times)
            lo, hi = (beta, hi) if test(beta) else (lo, beta)
        return lo, hi
    hi = beta
    while lo == 0.0:
        beta /= 4.0
        if beta < _BETA_FLOOR:
            return _impossible_slow(times, test.limiting)
        lo, hi = (beta, hi) if test(beta) else (lo, beta)
    return lo, hi


def _feasible_static(platform: Platform, Us: FloatArray, solver: str) -> NDArray[np.bool_]:
    """allocate_batch(...).feasible of the static parts, each distinct one allocated once (one per attitude)."""
    uniq, inv = unique_rows(Us)
    return np.asarray(allocate_decided(platform, uniq, solver).feasible, dtype=bool)[inv.reshape(-1)]


def _impossible_at_rest(platform: Platform, W: RequiredWrench, solver: str) -> TimeScaling | None:
    """``impossible`` when a sample needs an unactuated wrench or its static part is infeasible; else None."""
    times = W.t
    un_static, un_dyn = unactuated_flags(platform, W)
    st = _feasible_static(platform, W.U_static, solver) & ~un_static
    if np.any(un_dyn):
        k = int(np.flatnonzero(un_dyn)[0])
        why = (
            f"no time scale can help: U_d at t = {times[k]:.3f} s needs a wrench along an unactuated direction "
            "(e.g. torque about the bar of a rank-5 design, Eq. (16))"
        )
        return TimeScaling(ScaleStatus.IMPOSSIBLE, math.inf, why, float(times[k]))
    if not np.all(st):
        k = int(np.flatnonzero(~st)[0])
        why = f"no time scale can help: the static part G(R_d) - F_e is infeasible at t = {times[k]:.3f} s"
        return TimeScaling(ScaleStatus.IMPOSSIBLE, math.inf, why, float(times[k]))
    return None


def _static_at_limit(
    platform: Platform, W: RequiredWrench, active: NDArray[np.intp], solver: str
) -> TimeScaling | None:
    """``impossible`` when a moving sample's static part is within STATIC_RTOL of the limit (module docstring)."""
    inside = static_inside(platform, W.U_static[active], solver)
    if np.all(inside):
        return None
    k = int(active[np.flatnonzero(~inside)[0]])
    why = (
        f"no time scale can help: the task moves at t = {W.t[k]:.3f} s while its static part G(R_d) - F_e "
        f"is at the limit of the feasible set (inside it by less than {STATIC_RTOL:g}, relative)"
    )
    return TimeScaling(ScaleStatus.IMPOSSIBLE, math.inf, why, float(W.t[k]))


def _verified(platform: Platform, task: Task, alpha: float, n: int, solver: str) -> tuple[float, Task, Certification]:
    """Step alpha up until the retimed task certifies (at most 6 times).

    Each step is ALPHA_MARGIN, or, when samples of the retimed task are infeasible, the largest local
    slow-down they need (times 1 + ALPHA_MARGIN): a search that fell short (e.g. on a grid coarser than
    the retimed task's dense check) is corrected in one step rather than refuted six times.
    """
    for _ in range(6):
        retimed = task.retimed(alpha)
        try:
            check = certify(platform, retimed, samples=n, solver=solver)
        except SolverError:
            check = None  # a solver failure on the boundary: step away from it and retry
        if check is not None and check.certified:
            return alpha, retimed, check
        need = 1.0
        if check is not None and check.n_infeasible:
            slow = check.slowdown[~check.feasible]
            if not np.all(np.isfinite(slow)):
                break  # infeasible at any speed there: the search was wrong, stepping cannot help
            need = float(slow.max())
        alpha *= max(need, 1.0) * (1.0 + ALPHA_MARGIN)
    raise SolverError(f"task {task.name} retimed by alpha = {alpha:.6g} did not certify (bisection inconsistent)")


def _static(times: FloatArray) -> TimeScaling:
    why = f"feasible even {math.sqrt(_BETA_CAP):.0e} times faster: timing does not matter"
    return TimeScaling(ScaleStatus.STATIC, 0.0, why, -1.0)


def _impossible_slow(times: FloatArray, k: int) -> TimeScaling:
    why = (
        f"no time scale can help: U_d at t = {times[k]:.3f} s stays infeasible even "
        f"{1 / math.sqrt(_BETA_FLOOR):.0e} times slower"
    )
    return TimeScaling(ScaleStatus.IMPOSSIBLE, math.inf, why, float(times[k]))


def _by_bisection(
    platform: Platform, Us: FloatArray, Ud: FloatArray, active: NDArray[np.intp], times: FloatArray, solver: str
) -> tuple[float, int] | TimeScaling:
    """(beta lower end, limiting sample) by global bisection (docs/conventions.md §7.3), or the result."""
    test = _BetaTest(platform, Us[active], Ud[active], active, solver)
    br = _bracket(test, times)
    if isinstance(br, TimeScaling):
        return br
    lo, hi = br
    while hi / lo > 1.0 + _GLOBAL_RTOL:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if test(mid) else (lo, mid)
    return lo, test.limiting


def _by_rays(
    platform: Platform, Us: FloatArray, Ud: FloatArray, active: NDArray[np.intp], times: FloatArray, solver: str
) -> tuple[float, int] | TimeScaling | None:
    """(certified lower bound of min_t beta_max, its sample) by ray shooting, the result, or None (use bisection)."""
    r = min_beta_rays(platform, Us[active], Ud[active], solver)
    if r is None:
        return None
    if r.lo >= _STATIC_BETA:
        return _static(times)
    if r.lo < _IMPOSSIBLE_BETA:
        return _impossible_slow(times, int(active[r.index]))
    return r.lo, int(active[r.index])


def time_scale(
    platform: Platform, task: Task, samples: int | None = None, rate: float | None = None, solver: str = "auto"
) -> TimeScaling:
    """Smallest uniform time scale alpha that certifies the task (docs/conventions.md §7).

    min_t beta_max is bracketed to ~1e-9 relative by certified ray shooting
    (:mod:`~smqtool.trajectory.beta_max`); where rays do not apply, by the
    global bisection of docs/conventions.md §7.3 (beta to a relative width of
    1e-6). alpha = (1 + ALPHA_MARGIN) / sqrt(beta). The retimed tasks are then
    certified from scratch at the same path points (the same number of
    samples, times scaled by alpha): at alpha it must certify (full
    :class:`Certification` returned), at BELOW_FACTOR * alpha it must not
    (verdict returned).

    Parameters
    ----------
    platform : Platform
    task : Task
    samples, rate :
        As for :func:`~smqtool.trajectory.certify.certify` (the sample count is fixed from the task as given).
    solver : str

    Raises
    ------
    SolverError
        When the retimed task fails to certify at the computed alpha (a numerical
        inconsistency between the beta search and re-certification).
    """
    return _time_scale(platform, task, samples, rate, solver, "rays")


def _time_scale(
    platform: Platform, task: Task, samples: int | None, rate: float | None, solver: str, method: str
) -> TimeScaling:
    """:func:`time_scale` with the method for min_t beta_max chosen (one of METHODS; tests compare them)."""
    if method not in METHODS:
        raise ArgumentError("method", f"must be one of {', '.join(METHODS)}, got {method!r}")
    user = task.times(samples, rate)
    n = user.size
    # Search on the between-sample grid, so that the retimed task passes certify's dense check.
    dense = dense_times(task, user)
    times = user if dense is None else dense
    W = actuated_wrench(platform, task, times)
    early = _impossible_at_rest(platform, W, solver)
    if early is not None:
        return early
    Us, Ud = W.U_static, W.U_dyn
    scale = 1.0 + np.abs(Us).max(axis=1)
    active = np.flatnonzero(np.abs(Ud).max(axis=1) > 1e-9 * scale)
    if active.size == 0:
        why = "U_d does not depend on timing (no motion): any speed is feasible"
        return TimeScaling(ScaleStatus.STATIC, 0.0, why, -1.0)
    at_limit = _static_at_limit(platform, W, active, solver)
    if at_limit is not None:
        return at_limit
    found = _by_rays(platform, Us, Ud, active, times, solver) if method == "rays" else None
    if found is None:
        found = _by_bisection(platform, Us, Ud, active, times, solver)
    if isinstance(found, TimeScaling):
        return found
    lo, limiting = found
    alpha, retimed, check = _verified(platform, task, (1.0 + ALPHA_MARGIN) / math.sqrt(lo), n, solver)
    below = _certified(platform, task.retimed(alpha * BELOW_FACTOR), n, solver, BELOW_FACTOR * alpha * times[limiting])
    verdict = "slower" if alpha > 1 else "faster"
    factor = alpha if alpha > 1 else 1 / alpha
    reason = (
        f"flying {factor:.4g} times {verdict} (alpha = {alpha:.6g}) is the limit; set by t = {times[limiting]:.3f} s"
    )
    return TimeScaling(ScaleStatus.SCALED, alpha, reason, float(times[limiting]), retimed, check, below)
