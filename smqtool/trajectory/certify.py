"""Per-sample certification of a task (Proposition 2) and uniform time scaling (NOTES.md §7).

A task is *certified* for a design when, at every sample, the required wrench
U_d (:mod:`~smqtool.trajectory.inverse_dynamics`) lies in the feasible set
𝒰 = {-B Lambda : Lambda_i in K_i}, i.e. the optimal allocation (9)-(12)
exists. The certificate is sampled: it says nothing about the instants between
samples (choose the rate accordingly).

Time scaling: flying the same path as x_d(t / alpha) gives, at the same path
point, U(beta) = U_static + beta U_dyn with beta = 1 / alpha^2. 𝒰 is convex
and U_static in 𝒰 (checked), so the feasible betas of a sample form an interval
[0, beta_max(t)] and the smallest certified alpha is
alpha* = max_t 1 / sqrt(beta_max(t)) = 1 / sqrt(min_t beta_max(t)). We find
min_t beta_max by geometric bisection on a global beta, each step one batch
allocation over the samples not yet known to be feasible beyond it (samples
proved feasible at some beta >= the current upper bound are dropped). If
U_static is infeasible somewhere, no time scale can help.

Between samples: besides the samples asked for, every certification also
checks a denser grid (DENSE_FACTOR times the samples, and at least
DENSE_MIN_RATE Hz); a violation found only there makes the task NOT certified
and is reported as such (``dense_infeasible``, ``dense_first_infeasible_time``).

Rank-5 designs (collinear attachment points): the task fixes position and the
bar's pointing direction, and leaves the roll about the bar to the internal
dynamics (Section V, Lemma 1). The certificate therefore keeps only the
actuated part ``Omega_a^T Delta_a^T U_d`` of the required wrench (passive
decomposition (31), :class:`~smqtool.model.decomposition.PassiveDecomposition`),
which is what the control law (37) commands at zero tracking error; the
dropped roll torque is what swings the roll. For tasks with constant pointing
(the bundled ones) it is zero.

Differences to the paper: Section III-B checks feasibility by plotting U_d
against 𝒰 (Fig. 4); here it is decided sample by sample with the allocator,
and the time scale is computed rather than found by trial. For rank-5 designs
the actuated part of U_d is certified (above).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.batch import BatchAllocation, allocate_batch
from smqtool.errors import SolverError
from smqtool.model.actuation import analyse_actuation
from smqtool.model.decomposition import PassiveDecomposition
from smqtool.model.platform import Platform
from smqtool.trajectory.inverse_dynamics import RequiredWrench, required_wrench
from smqtool.trajectory.task import MAX_SAMPLES, Task

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = ["BELOW_FACTOR", "Certification", "QuadrotorPeak", "TimeScaling", "WorstSample", "certify", "time_scale"]

#: A wrench component along an unactuated direction above this, relative to 1 + max|U|, is infeasible.
UNACTUATED_TOL = 1e-9
#: The between-sample check uses this many times the samples asked for ...
DENSE_FACTOR = 4
#: ... and at least this rate [Hz].
DENSE_MIN_RATE = 200.0
#: The time scale found is rounded up by this much (relative), off the feasibility boundary.
ALPHA_MARGIN = 1e-3
#: The time-scaling check: alpha * BELOW_FACTOR must NOT certify.
BELOW_FACTOR = 0.98
_BETA_FLOOR = 1e-12  # beta below this (alpha > 1e6) counts as "only at rest"
_BETA_CAP = 1e8  # beta above this (alpha < 1e-4) counts as "timing does not matter"
_LOCAL_ITERS = 14
_GLOBAL_RTOL = 1e-6  # relative width of the final beta bracket


@dataclass(frozen=True)
class WorstSample:
    """The sample closest to (or furthest beyond) the limits.

    Attributes
    ----------
    index : int
        Sample index.
    time : float
        [s].
    quadrotor : str
        The quadrotor whose limit binds ("" when U_d is infeasible even at rest).
    limit : str
        ``thrust`` or ``joint`` for a feasible sample; for an infeasible one the
        limit that binds when the sample is slowed down to feasibility, or
        ``infeasible`` when no slow-down helps (static part infeasible).
    measure : str
        ``utilisation`` (feasible: the largest thrust or tilt use, 1 = at the
        limit) or ``slowdown`` (infeasible: the local time-scale factor this
        sample alone needs, inf when none helps).
    value : float
        The value of ``measure``.
    """

    index: int
    time: float
    quadrotor: str
    limit: str
    measure: str
    value: float


@dataclass(frozen=True)
class QuadrotorPeak:
    """Peak use of one quadrotor over the feasible samples.

    Attributes
    ----------
    name : str
    thrust_use, tilt_use : float
        Largest |Lambda_i| / lambda_bar_i and tilt_i / phi_i.
    thrust : float
        Largest |Lambda_i| [N].
    tilt : float
        Largest tilt of Lambda_i from p_i [rad].
    thrust_time, tilt_time : float or None
        When they occur [s]; None when no sample is feasible.
    """

    name: str
    thrust_use: float
    tilt_use: float
    thrust: float
    tilt: float
    thrust_time: float | None
    tilt_time: float | None


@dataclass(frozen=True)
class Certification:
    """Result of :func:`certify`.

    Attributes
    ----------
    task, design : str
        Names.
    certified : bool
        True iff every sample is feasible.
    feasible : ndarray, shape (m,), bool
        Per-sample verdict: the allocation exists and U_d has no component
        along an unactuated wrench direction (rank-5 designs, Eq. (16)).
    wrench : RequiredWrench
        U_d at the samples (``wrench.t`` are the times).
    allocation : BatchAllocation
        Optimal allocations (zeros where infeasible; read with ``feasible``:
        a sample flagged unactuated may hold a near-allocation there).
    utilisation : ndarray, shape (m,)
        max_i max(thrust_use_i, tilt_use_i); +inf where infeasible.
    slowdown : ndarray, shape (m,)
        Local time-scale factor 1/sqrt(beta_max) an infeasible sample needs
        (inf when U_static itself is infeasible); 1 where feasible as given.
    static_feasible : ndarray, shape (m,), bool
        Whether U_static = G(R_d) - F_e is feasible (computed where the sample is infeasible; True elsewhere).
    worst : WorstSample
    peaks : tuple of QuadrotorPeak
    dense_samples : int
        Size of the between-sample check grid (0 when the samples were already as dense).
    dense_infeasible : int
        Infeasible samples on that grid (any makes the task NOT certified).
    dense_first_infeasible_time : float or None
        The first of them [s].
    """

    task: str
    design: str
    certified: bool
    feasible: BoolArray
    wrench: RequiredWrench
    allocation: BatchAllocation
    utilisation: FloatArray
    slowdown: FloatArray
    static_feasible: BoolArray
    worst: WorstSample
    peaks: tuple[QuadrotorPeak, ...]
    dense_samples: int = 0
    dense_infeasible: int = 0
    dense_first_infeasible_time: float | None = None

    @property
    def t(self) -> FloatArray:
        """Sample times, shape (m,) [s]."""
        return self.wrench.t

    @property
    def n_infeasible(self) -> int:
        """Number of infeasible samples."""
        return int(np.count_nonzero(~self.feasible))


def _wrench(platform: Platform, task: Task, times: FloatArray) -> RequiredWrench:
    """U_d at the times; for rank-5 designs only its actuated part (module docstring)."""
    W = required_wrench(platform, task, times)
    act = analyse_actuation(platform)
    if act.rank != 5 or act.unactuated_axis is None:
        return W
    pd = PassiveDecomposition(platform)
    Us, Ud = pd.actuated_part(W.U_static), pd.actuated_part(W.U_dyn)
    return replace(W, U=Us + Ud, U_static=Us, U_dyn=Ud)


def _dense_times(task: Task, times: FloatArray) -> FloatArray | None:
    """The between-sample grid for ``times``, or None when ``times`` is already as dense."""
    t0, t1 = float(times[0]), float(times[-1])
    m = max(DENSE_FACTOR * (times.size - 1) + 1, int(math.ceil((t1 - t0) * DENSE_MIN_RATE)) + 1)
    m = min(m, MAX_SAMPLES)
    if m <= times.size or t1 <= t0:
        return None
    return np.linspace(t0, t1, m)


def _feasible_flags(platform: Platform, W: RequiredWrench, solver: str) -> BoolArray:
    """Verdict per sample (allocation exists and nothing along unactuated directions)."""
    un_static, un_dyn = _unactuated_flags(platform, W)
    return np.asarray(_probe(platform, W.U, solver) & ~un_static & ~un_dyn, dtype=bool)


def _unactuated_flags(platform: Platform, W: RequiredWrench) -> tuple[BoolArray, BoolArray]:
    """Whether U_static and U_dyn have a component in null(B^T) (unactuated directions, Eq. (16)).

    No allocation produces such a component exactly, but allocators solve
    B Lambda = -U only to a tolerance, so a small one (e.g. a torque about the
    bar of an S2Q from combined yaw and pitch rates) could pass as feasible
    once scaled down by a slow time scale. It is therefore checked here
    exactly: a component above UNACTUATED_TOL (1 + max|U|) is infeasible at
    any time scale. Always False for rank-6 designs.
    """
    N = analyse_actuation(platform).unactuated
    if N.shape[1] == 0:
        z = np.zeros(W.U.shape[0], dtype=bool)
        return z, z.copy()
    tol = UNACTUATED_TOL * (1.0 + np.abs(W.U).max(axis=1))
    return np.abs(W.U_static @ N).max(axis=1) > tol, np.abs(W.U_dyn @ N).max(axis=1) > tol


def _binding(platform: Platform, a: BatchAllocation, k: int) -> tuple[str, str, float]:
    """(quadrotor, limit, use) of the largest use at sample k of a feasible allocation."""
    tu, au = a.thrust_use[k], a.tilt_use[k]
    i_t, i_a = int(np.argmax(tu)), int(np.argmax(au))
    if tu[i_t] >= au[i_a]:
        return platform.quadrotors[i_t].name, "thrust", float(tu[i_t])
    return platform.quadrotors[i_a].name, "joint", float(au[i_a])


def _probe(platform: Platform, U: FloatArray, solver: str) -> BoolArray:
    """Feasibility of probe wrenches (m, 6) for the bisections; a solver failure counts as infeasible.

    Bisection probes converge on the boundary of 𝒰, where the feasible set of
    (9)-(12) shrinks to a point and interior-point solvers may stop with a
    numerical error. Counting such a probe as infeasible is conservative (it
    can only make alpha larger), and the final alpha is verified by a full
    certification of the retimed task.
    """
    try:
        return allocate_batch(platform, U, solver).feasible
    except SolverError:
        out = np.zeros(U.shape[0], dtype=bool)
        for k in range(U.shape[0]):
            try:
                out[k] = bool(allocate_batch(platform, U[k : k + 1], solver).feasible[0])
            except SolverError:
                out[k] = False
        return out


def _local_beta(
    platform: Platform, Us: FloatArray, Ud: FloatArray, solver: str
) -> tuple[FloatArray, BoolArray, BatchAllocation]:
    """Per-sample beta_max in (floor, 1) for samples infeasible at beta = 1 with U_static feasible.

    Bisection on beta in [floor, 1], vectorised over the samples (_LOCAL_ITERS
    halvings: beta to 2^-14 ~ 6e-5 absolute). Returns (beta_lo, ok, alloc at
    beta_lo) where ok is False when even beta = floor is infeasible.
    """
    lo = np.full(Us.shape[0], _BETA_FLOOR)
    hi = np.ones(Us.shape[0])
    ok = _probe(platform, Us + lo[:, None] * Ud, solver)
    idx = np.flatnonzero(ok)
    for _ in range(_LOCAL_ITERS):
        if idx.size == 0:
            break
        mid = 0.5 * (lo[idx] + hi[idx])
        f = _probe(platform, Us[idx] + mid[:, None] * Ud[idx], solver)
        lo[idx] = np.where(f, mid, lo[idx])
        hi[idx] = np.where(f, hi[idx], mid)
    return lo, ok, _allocate_robust(platform, Us + lo[:, None] * Ud, solver)


def _allocate_robust(platform: Platform, U: FloatArray, solver: str) -> BatchAllocation:
    """allocate_batch, falling back to one sample at a time; a sample whose solver fails is infeasible."""
    try:
        return allocate_batch(platform, U, solver)
    except SolverError:
        parts = []
        for k in range(U.shape[0]):
            try:
                parts.append(allocate_batch(platform, U[k : k + 1], solver))
            except SolverError:
                n = platform.n
                z = np.zeros((1, n))
                parts.append(
                    BatchAllocation(
                        U[k : k + 1], np.zeros(1, bool), np.zeros((1, n, 3)), np.full(1, np.inf), z, z, z, solver
                    )
                )
        return BatchAllocation(
            U=U,
            feasible=np.concatenate([b.feasible for b in parts]),
            Lambda=np.concatenate([b.Lambda for b in parts]),
            cost=np.concatenate([b.cost for b in parts]),
            thrust_use=np.concatenate([b.thrust_use for b in parts]),
            tilt_use=np.concatenate([b.tilt_use for b in parts]),
            tilt=np.concatenate([b.tilt for b in parts]),
            solver=parts[0].solver,
        )


def certify(
    platform: Platform,
    task: Task,
    samples: int | None = None,
    rate: float | None = None,
    t: ArrayLike | None = None,
    solver: str = "auto",
) -> Certification:
    """Certify a task for a design, sample by sample.

    Parameters
    ----------
    platform : Platform
    task : Task
    samples, rate : optional
        Sample count or rate [Hz] (see :meth:`Task.times`); or give ``t``.
    t : array_like, shape (m,), optional
        Explicit sample times [s].
    solver : str
        Allocation solver for :func:`~smqtool.allocation.batch.allocate_batch`.

    Returns
    -------
    Certification

    Raises
    ------
    TaskError
        Task/design combinations that cannot be asked for (see
        :func:`~smqtool.trajectory.inverse_dynamics.check_task_for_platform`).
    """
    times = task.times(samples, rate) if t is None else np.atleast_1d(np.asarray(t, dtype=float))
    W = _wrench(platform, task, times)
    a = allocate_batch(platform, W.U, solver)
    un_static, un_dyn = _unactuated_flags(platform, W)
    feas = a.feasible & ~un_static & ~un_dyn
    m = times.size
    use = np.where(feas, np.maximum(a.thrust_use.max(axis=1), a.tilt_use.max(axis=1)), np.inf)
    slow = np.ones(m)
    static_ok = np.ones(m, dtype=bool)
    bad = np.flatnonzero(~feas)
    worst: WorstSample
    if bad.size:
        st = allocate_batch(platform, W.U_static[bad], solver).feasible & ~un_static[bad]
        static_ok[bad] = st
        slow[bad[~st]] = np.inf
        slow[bad[un_dyn[bad]]] = np.inf
        dyn = bad[st & ~un_dyn[bad]]
        local_alloc = None
        if dyn.size:
            lo, ok, local_alloc = _local_beta(platform, W.U_static[dyn], W.U_dyn[dyn], solver)
            slow[dyn] = np.where(ok, 1.0 / np.sqrt(lo), np.inf)
        k = int(bad[np.argmax(slow[bad])])
        j = np.flatnonzero(dyn == k)
        if un_static[k] or un_dyn[k]:
            worst = WorstSample(k, float(times[k]), "", "unactuated", "slowdown", math.inf)
        elif not static_ok[k] or j.size == 0 or local_alloc is None or not local_alloc.feasible[int(j[0])]:
            worst = WorstSample(k, float(times[k]), "", "infeasible", "slowdown", math.inf)
        else:
            q, lim, _ = _binding(platform, local_alloc, int(j[0]))
            worst = WorstSample(k, float(times[k]), q, lim, "slowdown", float(slow[k]))
    else:
        k = int(np.argmax(use))
        q, lim, u = _binding(platform, a, k)
        worst = WorstSample(k, float(times[k]), q, lim, "utilisation", u)
    peaks = []
    any_feas = bool(np.any(feas))
    for i, quad in enumerate(platform.quadrotors):
        kt = int(np.argmax(a.thrust_use[:, i]))
        ka = int(np.argmax(a.tilt_use[:, i]))
        peaks.append(
            QuadrotorPeak(
                name=quad.name,
                thrust_use=float(a.thrust_use[kt, i]),
                tilt_use=float(a.tilt_use[ka, i]),
                thrust=float(a.thrust_use[kt, i] * platform.max_thrust[i]),
                tilt=float(a.tilt[ka, i]),
                thrust_time=float(times[kt]) if any_feas else None,
                tilt_time=float(times[ka]) if any_feas else None,
            )
        )
    dense = _dense_times(task, times) if t is None else None
    dense_bad = 0
    dense_first = None
    dense_n = 0
    if dense is not None:
        fd = _feasible_flags(platform, _wrench(platform, task, dense), solver)
        dense_n = int(dense.size)
        dense_bad = int(np.count_nonzero(~fd))
        if dense_bad:
            dense_first = float(dense[int(np.flatnonzero(~fd)[0])])
    return Certification(
        task=task.name,
        design=platform.name,
        certified=bool(np.all(feas)) and dense_bad == 0,
        feasible=feas,
        wrench=W,
        allocation=a,
        utilisation=use,
        slowdown=slow,
        static_feasible=static_ok,
        worst=worst,
        peaks=tuple(peaks),
        dense_samples=dense_n,
        dense_infeasible=dense_bad,
        dense_first_infeasible_time=dense_first,
    )


@dataclass(frozen=True)
class TimeScaling:
    """Result of :func:`time_scale`.

    Attributes
    ----------
    status : str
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
        Time in the task as given [s] of the sample that fixes alpha (or of the
        first infeasible static sample for ``impossible``); -1 for ``static``.
    retimed : Task or None
        The task retimed by alpha (``scaled`` only).
    check : Certification or None
        Certification of ``retimed`` (must be certified).
    below_certified : bool or None
        Verdict for the task retimed by BELOW_FACTOR * alpha (must be False).
    """

    status: str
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


def _certified(platform: Platform, task: Task, samples: int, solver: str) -> bool:
    """Verdict only (no explanation of infeasible samples): is every sample (and the dense grid) feasible?"""
    times = task.times(samples=samples)
    dense = _dense_times(task, times)
    grid = times if dense is None else dense  # the dense grid contains the samples' span at >= their density
    return bool(np.all(_feasible_flags(platform, _wrench(platform, task, grid), solver)))


def time_scale(
    platform: Platform, task: Task, samples: int | None = None, rate: float | None = None, solver: str = "auto"
) -> TimeScaling:
    """Smallest uniform time scale alpha that certifies the task (NOTES.md §7).

    The retimed tasks are certified from scratch at the same path points (the
    same number of samples, times scaled by alpha): at alpha it must certify
    (full :class:`Certification` returned), at BELOW_FACTOR * alpha it must
    not (verdict returned). alpha is bisected to a relative width of about
    5e-7 (beta to 1e-6).

    Parameters
    ----------
    platform : Platform
    task : Task
    samples, rate :
        As for :func:`certify` (the sample count is fixed from the task as given).
    solver : str

    Raises
    ------
    SolverError
        When the retimed task fails to certify at the computed alpha (a numerical
        inconsistency between bisection and re-certification).
    """
    n = task.times(samples, rate).size
    # Bisect on the between-sample grid, so that the retimed task passes certify's dense check.
    user = task.times(samples, rate)
    times = _dense_times(task, user)
    times = user if times is None else times
    W = _wrench(platform, task, times)
    un_static, un_dyn = _unactuated_flags(platform, W)
    st = allocate_batch(platform, W.U_static, solver).feasible & ~un_static
    if np.any(un_dyn):
        k = int(np.flatnonzero(un_dyn)[0])
        return TimeScaling(
            "impossible",
            math.inf,
            f"no time scale can help: U_d at t = {times[k]:.3f} s needs a wrench along an unactuated direction "
            "(e.g. torque about the bar of a rank-5 design, Eq. (16))",
            float(times[k]),
        )
    if not np.all(st):
        k = int(np.flatnonzero(~st)[0])
        return TimeScaling(
            "impossible",
            math.inf,
            f"no time scale can help: the static part G(R_d) - F_e is infeasible at t = {times[k]:.3f} s",
            float(times[k]),
        )
    Us, Ud = W.U_static, W.U_dyn
    scale = 1.0 + np.abs(Us).max(axis=1)
    active = np.flatnonzero(np.abs(Ud).max(axis=1) > 1e-9 * scale)
    if active.size == 0:
        return TimeScaling("static", 0.0, "U_d does not depend on timing (no motion): any speed is feasible", -1.0)
    Us, Ud = Us[active], Ud[active]
    known = np.zeros(active.size)  # largest beta verified feasible per sample
    lo, hi = 0.0, math.inf
    limiting = int(active[0])

    def test(beta: float) -> bool:
        nonlocal limiting
        sel = np.flatnonzero(known < beta)
        if sel.size == 0:
            return True
        f = _probe(platform, Us[sel] + beta * Ud[sel], solver)
        known[sel[f]] = beta
        if not np.all(f):
            limiting = int(active[sel[np.flatnonzero(~f)[0]]])
        return bool(np.all(f))

    beta = 1.0
    if test(beta):
        lo = beta
        while hi == math.inf:
            beta *= 4.0
            if beta > _BETA_CAP:
                return TimeScaling(
                    "static",
                    0.0,
                    f"feasible even {math.sqrt(_BETA_CAP):.0e} times faster: timing does not matter",
                    -1.0,
                )
            if test(beta):
                lo = beta
            else:
                hi = beta
    else:
        hi = beta
        while lo == 0.0:
            beta /= 4.0
            if beta < _BETA_FLOOR:
                return TimeScaling(
                    "impossible",
                    math.inf,
                    f"no time scale can help: U_d at t = {times[limiting]:.3f} s stays infeasible even "
                    f"{1 / math.sqrt(_BETA_FLOOR):.0e} times slower",
                    float(times[limiting]),
                )
            if test(beta):
                lo = beta
            else:
                hi = beta
    while hi / lo > 1.0 + _GLOBAL_RTOL:
        mid = math.sqrt(lo * hi)
        if test(mid):
            lo = mid
        else:
            hi = mid
    alpha = (1.0 + ALPHA_MARGIN) / math.sqrt(lo)
    for _ in range(6):
        retimed = task.retimed(alpha)
        try:
            check = certify(platform, retimed, samples=n, solver=solver)
        except SolverError:
            check = None  # a solver failure on the boundary: step away from it and retry
        if check is not None and check.certified:
            break
        alpha *= 1.0 + ALPHA_MARGIN
    else:
        raise SolverError(f"task {task.name} retimed by alpha = {alpha:.6g} did not certify (bisection inconsistent)")
    assert check is not None
    below = _certified(platform, task.retimed(alpha * BELOW_FACTOR), n, solver)
    verdict = "slower" if alpha > 1 else "faster"
    factor = alpha if alpha > 1 else 1 / alpha
    reason = (
        f"flying {factor:.4g} times {verdict} (alpha = {alpha:.6g}) is the limit; set by t = {times[limiting]:.3f} s"
    )
    return TimeScaling("scaled", alpha, reason, float(times[limiting]), retimed, check, below)
