"""Per-sample certification of a task (Proposition 2).

A task is *certified* for a design when, at every sample, the required wrench
U_d (:mod:`~smqtool.trajectory.inverse_dynamics`) lies in the feasible set
𝒰 = {-B Lambda : Lambda_i in K_i}, i.e. the optimal allocation (9)-(12)
exists. The certificate is sampled: it says nothing about the instants between
samples (choose the rate accordingly).

Uniform time scaling is :mod:`smqtool.trajectory.time_scaling`.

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
against 𝒰 (Fig. 4); here it is decided sample by sample with the allocator.
For rank-5 designs
the actuated part of U_d is certified (above).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.batch import BatchAllocation
from smqtool.model.platform import Platform
from smqtool.trajectory.feasibility import (
    actuated_wrench,
    allocate_decided,
    dense_times,
    feasible_flags,
    local_beta,
    static_inside,
    unactuated_flags,
)
from smqtool.trajectory.inverse_dynamics import RequiredWrench
from smqtool.trajectory.status import Limit, Measure
from smqtool.trajectory.tasks.task import Task

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = ["Certification", "QuadrotorPeak", "WorstSample", "certify"]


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
    limit : Limit
        ``thrust`` or ``joint`` for a feasible sample; for an infeasible one the
        limit that binds when the sample is slowed down to feasibility,
        ``unactuated`` (a wrench along an unactuated direction) or
        ``infeasible`` when no slow-down helps (static part infeasible).
    measure : Measure
        ``utilisation`` (feasible: the largest thrust or tilt use, 1 = at the
        limit) or ``slowdown`` (infeasible: the local time-scale factor this
        sample alone needs, inf when none helps).
    value : float
        The value of ``measure``.
    reason : str
        One sentence for people.
    """

    index: int
    time: float
    quadrotor: str
    limit: Limit
    measure: Measure
    value: float
    reason: str = ""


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
        (inf when U_static itself is infeasible, or inside 𝒰 by less than
        :data:`~smqtool.trajectory.feasibility.STATIC_RTOL`, relative:
        docs/conventions.md §7.3); 1 where feasible as given.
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


def _binding(platform: Platform, a: BatchAllocation, k: int) -> tuple[str, Limit, float]:
    """(quadrotor, limit, use) of the largest use at sample k of a feasible allocation."""
    tu, au = a.thrust_use[k], a.tilt_use[k]
    i_t, i_a = int(np.argmax(tu)), int(np.argmax(au))
    if tu[i_t] >= au[i_a]:
        return platform.quadrotors[i_t].name, Limit.THRUST, float(tu[i_t])
    return platform.quadrotors[i_a].name, Limit.JOINT, float(au[i_a])


def _explain_infeasible(
    platform: Platform, W: RequiredWrench, a_feas: BoolArray, flags: tuple[BoolArray, BoolArray], solver: str
) -> tuple[FloatArray, BoolArray, WorstSample]:
    """Slow-down per sample, static feasibility and the worst sample, when some samples are infeasible."""
    un_static, un_dyn = flags
    times = W.t
    m = times.size
    slow = np.ones(m)
    static_ok = np.ones(m, dtype=bool)
    bad = np.flatnonzero(~a_feas)
    st = allocate_decided(platform, W.U_static[bad], solver).feasible & ~un_static[bad]
    static_ok[bad] = st
    slow[bad[~st]] = np.inf
    slow[bad[un_dyn[bad]]] = np.inf
    dyn = bad[st & ~un_dyn[bad]]
    at_limit = dyn[~static_inside(platform, W.U_static[dyn], solver)] if dyn.size else dyn
    slow[at_limit] = np.inf  # a moving sample whose static part is at the limit: no slow-down resolves it
    dyn = np.setdiff1d(dyn, at_limit)
    local_alloc = None
    if dyn.size:
        lo, ok, local_alloc = local_beta(platform, W.U_static[dyn], W.U_dyn[dyn], solver)
        slow[dyn] = np.where(ok, 1.0 / np.sqrt(lo), np.inf)
    k = int(bad[np.argmax(slow[bad])])
    j = np.flatnonzero(dyn == k)
    tk = float(times[k])
    if un_static[k] or un_dyn[k]:
        why = "needs a wrench along an unactuated direction: infeasible at any speed"
        return slow, static_ok, WorstSample(k, tk, "", Limit.UNACTUATED, Measure.SLOWDOWN, math.inf, why)
    if np.any(at_limit == k):
        why = "moves while its static part is at the limit of the feasible set: infeasible at any speed"
        return slow, static_ok, WorstSample(k, tk, "", Limit.INFEASIBLE, Measure.SLOWDOWN, math.inf, why)
    if not static_ok[k] or j.size == 0 or local_alloc is None or not local_alloc.feasible[int(j[0])]:
        why = "no allocation even when slowed down: infeasible at any speed"
        return slow, static_ok, WorstSample(k, tk, "", Limit.INFEASIBLE, Measure.SLOWDOWN, math.inf, why)
    q, lim, _ = _binding(platform, local_alloc, int(j[0]))
    why = f"infeasible as given; {slow[k]:.3f}x slower {q} meets its {lim} limit"
    return slow, static_ok, WorstSample(k, tk, q, lim, Measure.SLOWDOWN, float(slow[k]), why)


def _peaks(platform: Platform, a: BatchAllocation, feas: BoolArray, times: FloatArray) -> tuple[QuadrotorPeak, ...]:
    """Per-quadrotor peak thrust and tilt use (and when) over the samples."""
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
    return tuple(peaks)


def _dense_check(platform: Platform, task: Task, times: FloatArray, solver: str) -> tuple[int, int, float | None]:
    """(grid size, infeasible points, first infeasible time) of the between-sample check; zeros when not needed."""
    dense = dense_times(task, times)
    if dense is None:
        return 0, 0, None
    fd = feasible_flags(platform, actuated_wrench(platform, task, dense), solver)
    n_bad = int(np.count_nonzero(~fd))
    first = float(dense[int(np.flatnonzero(~fd)[0])]) if n_bad else None
    return int(dense.size), n_bad, first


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
        Explicit sample times [s] (then no between-sample check).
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
    W = actuated_wrench(platform, task, times)
    a = allocate_decided(platform, W.U, solver)
    un_static, un_dyn = unactuated_flags(platform, W)
    feas = a.feasible & ~un_static & ~un_dyn
    use = np.where(feas, np.maximum(a.thrust_use.max(axis=1), a.tilt_use.max(axis=1)), np.inf)
    if np.any(~feas):
        slow, static_ok, worst = _explain_infeasible(platform, W, feas, (un_static, un_dyn), solver)
    else:
        slow, static_ok = np.ones(times.size), np.ones(times.size, dtype=bool)
        k = int(np.argmax(use))
        q, lim, u = _binding(platform, a, k)
        why = f"feasible; {q} uses {100 * u:.1f}% of its {lim} limit"
        worst = WorstSample(k, float(times[k]), q, lim, Measure.UTILISATION, u, why)
    peaks = _peaks(platform, a, feas, times)
    dense_n, dense_bad, dense_first = _dense_check(platform, task, times, solver) if t is None else (0, 0, None)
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
        peaks=peaks,
        dense_samples=dense_n,
        dense_infeasible=dense_bad,
        dense_first_infeasible_time=dense_first,
    )
