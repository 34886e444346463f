"""Feasibility of required wrenches at many samples: the building blocks of certification and time scaling.

The wrench certified is U_d from :mod:`~smqtool.trajectory.inverse_dynamics`;
for rank-5 designs only its actuated part (see
:mod:`smqtool.trajectory.certify`). A sample is feasible when the allocation
(9)-(12) exists (:func:`~smqtool.allocation.batch.allocate_batch`) and U_d
has no component along an unactuated wrench direction (Eq. (16)).

Between samples: besides the samples asked for, every certification also
checks a denser grid (DENSE_FACTOR times the samples, and at least
DENSE_MIN_RATE Hz); a violation found only there makes the task NOT certified
and is reported as such (``dense_infeasible``, ``dense_first_infeasible_time``).

Differences to the paper: none (these are the paper's feasibility test applied sample by sample).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import BatchAllocation, allocate_batch
from smqtool.errors import SolverError
from smqtool.model.decomposition import PassiveDecomposition
from smqtool.model.platform import Platform
from smqtool.trajectory.inverse_dynamics import RequiredWrench, required_wrench
from smqtool.trajectory.tasks.task import MAX_SAMPLES, Task

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = [
    "DENSE_FACTOR",
    "DENSE_MIN_RATE",
    "FALLBACK_SOLVER",
    "STATIC_RTOL",
    "UNACTUATED_TOL",
    "actuated_wrench",
    "allocate_decided",
    "allocate_robust",
    "dense_times",
    "feasible_flags",
    "interior_point",
    "local_beta",
    "probe",
    "static_inside",
    "unactuated_flags",
    "unique_rows",
]

#: A wrench component along an unactuated direction above this, relative to 1 + max|U|, is infeasible.
UNACTUATED_TOL = 1e-9
#: The between-sample check uses this many times the samples asked for ...
DENSE_FACTOR = 4
#: ... and at least this rate [Hz].
DENSE_MIN_RATE = 200.0
#: A moving sample's static part must lie inside 𝒰 by this much, relative (:func:`static_inside`).
STATIC_RTOL = 1e-6
#: Solver that decides a row the chosen one fails on (:func:`allocate_decided`, :func:`probe`).
FALLBACK_SOLVER = "auto"
_BETA_FLOOR = 1e-12  # beta below this (alpha > 1e6) counts as "only at rest"
_LOCAL_ITERS = 14


def actuated_wrench(platform: Platform, task: Task, times: FloatArray) -> RequiredWrench:
    """U_d at the times; for rank-5 designs only its actuated part (module docstring)."""
    W = required_wrench(platform, task, times)
    act = platform.actuation
    if act.rank != 5 or act.unactuated_axis is None:
        return W
    pd = PassiveDecomposition(platform)
    Us, Ud = pd.actuated_part(W.U_static), pd.actuated_part(W.U_dyn)
    return replace(W, U=Us + Ud, U_static=Us, U_dyn=Ud)


def dense_times(task: Task, times: FloatArray) -> FloatArray | None:
    """The between-sample grid for ``times``, or None when ``times`` is already as dense."""
    t0, t1 = float(times[0]), float(times[-1])
    m = max(DENSE_FACTOR * (times.size - 1) + 1, int(math.ceil((t1 - t0) * DENSE_MIN_RATE)) + 1)
    m = min(m, MAX_SAMPLES)
    if m <= times.size or t1 <= t0:
        return None
    return np.linspace(t0, t1, m)


def feasible_flags(platform: Platform, W: RequiredWrench, solver: str) -> BoolArray:
    """Verdict per sample (allocation exists and nothing along unactuated directions)."""
    un_static, un_dyn = unactuated_flags(platform, W)
    return np.asarray(probe(platform, W.U, solver) & ~un_static & ~un_dyn, dtype=bool)


def unactuated_flags(platform: Platform, W: RequiredWrench) -> tuple[BoolArray, BoolArray]:
    """Whether U_static and U_dyn have a component in null(B^T) (unactuated directions, Eq. (16)).

    No allocation produces such a component exactly, but allocators solve
    B Lambda = -U only to a tolerance, so a small one (e.g. a torque about the
    bar of an S2Q from combined yaw and pitch rates) could pass as feasible
    once scaled down by a slow time scale. It is therefore checked here
    exactly: a component above UNACTUATED_TOL (1 + max|U|) is infeasible at
    any time scale. Always False for rank-6 designs.
    """
    N = platform.actuation.unactuated
    if N.shape[1] == 0:
        z = np.zeros(W.U.shape[0], dtype=bool)
        return z, z.copy()
    tol = UNACTUATED_TOL * (1.0 + np.abs(W.U).max(axis=1))
    return np.abs(W.U_static @ N).max(axis=1) > tol, np.abs(W.U_dyn @ N).max(axis=1) > tol


def unique_rows(U: FloatArray) -> tuple[FloatArray, NDArray[np.intp]]:
    """``np.unique(U, axis=0, return_inverse=True)`` for finite rows: the same rows in the same order, faster.

    numpy sorts the rows as records (a comparison function call per pair of rows); here
    :func:`numpy.lexsort` sorts them by their columns, the first column the primary key, which is
    the same lexicographic order (a test checks the result equals numpy's).

    Parameters
    ----------
    U : ndarray, shape (m, k)
        Finite rows (wrenches (m, 6), F_O [N, N m]), m >= 1.

    Returns
    -------
    uniq : ndarray, shape (u, k)
        The distinct rows, in numpy's order.
    inv : ndarray, shape (m,)
        ``uniq[inv] == U``.
    """
    U = np.asarray(U, dtype=np.float64)
    order = np.lexsort(U.T[::-1])
    s = U[order]
    new = np.ones(s.shape[0], dtype=bool)
    new[1:] = np.any(s[1:] != s[:-1], axis=1)
    inv = np.empty(U.shape[0], dtype=np.intp)
    inv[order] = np.cumsum(new) - 1
    return s[new], inv


def probe(platform: Platform, U: FloatArray, solver: str) -> BoolArray:
    """Feasibility of probe wrenches (m, 6) for the bisections; a row both the chosen solver and
    FALLBACK_SOLVER fail on counts as infeasible.

    Bisection probes converge on the boundary of 𝒰, where the feasible set of
    (9)-(12) shrinks to a point and interior-point solvers may stop with a
    numerical error. Counting such a probe as infeasible is conservative (it
    can only make alpha larger), and the final alpha is verified by a full
    certification of the retimed task.

    Repeated rows are allocated once (the verdict of a row does not depend on the others): a task
    at constant attitude has one static wrench, and its straight stretches at constant speed one
    wrench each. On a design at the hover edge, whose every such wrench takes the allocators' slow
    path on the boundary, this took the rectangle's time scaling from 3.2 s to 0.02 s of CPU and its
    certification from 2.5 s to 0.8 s (same run).
    """
    if U.shape[0] > 1:
        uniq, inv = unique_rows(U)
        if uniq.shape[0] < U.shape[0]:
            return _probe_rows(platform, uniq, solver)[inv.reshape(-1)]
    return _probe_rows(platform, U, solver)


def _probe_rows(platform: Platform, U: FloatArray, solver: str) -> BoolArray:
    """:func:`probe` without the de-duplication."""
    try:
        return allocate_batch(platform, U, solver).feasible
    except SolverError:
        out = np.zeros(U.shape[0], dtype=bool)
        for k in range(U.shape[0]):
            b = _row(platform, U[k : k + 1], solver)
            out[k] = b is not None and bool(b.feasible[0])
        return out


def interior_point(platform: Platform) -> FloatArray:
    """c = -B Lambda_c, every thrust at half its bound along its joint axis: an interior point of 𝒰.

    Returns
    -------
    ndarray, shape (6,)
        F_O at x_c [N, N m]; in range(B) (interior relative to it for rank-5 designs).
    """
    lam = 0.5 * platform.max_thrust[:, None] * platform.p
    return np.asarray(-(platform.B @ lam.reshape(-1)), dtype=float)


def static_inside(platform: Platform, Us: FloatArray, solver: str) -> BoolArray:
    """Whether each static part lies inside 𝒰 by STATIC_RTOL, relative: c + (1 + STATIC_RTOL)(U_s - c) feasible.

    c is :func:`interior_point`, so the test is scale-free (a homothety about c: a design scaled in
    length, mass or gravity gives the same verdicts). A static part on the boundary of 𝒰, or closer to
    it than that, leaves no room for motion that the allocators' tolerances (1e-9) resolve: a design
    lifting exactly its weight can hover, but any lateral force costs lift it does not have
    (docs/conventions.md §7.3).

    Parameters
    ----------
    platform : Platform
    Us : ndarray, shape (m, 6)
        Static parts U_static, F_O at x_c [N, N m] (actuated parts for rank-5 designs).
    solver : str

    Returns
    -------
    ndarray, shape (m,), bool
    """
    c = interior_point(platform)
    return np.asarray(probe(platform, c + (1.0 + STATIC_RTOL) * (Us - c), solver), dtype=bool)


def local_beta(
    platform: Platform, Us: FloatArray, Ud: FloatArray, solver: str
) -> tuple[FloatArray, BoolArray, BatchAllocation]:
    """Per-sample beta_max in (floor, 1) for samples infeasible at beta = 1 with U_static feasible.

    Bisection on beta in [floor, 1], vectorised over the samples (_LOCAL_ITERS
    halvings: beta to 2^-14 ~ 6e-5 absolute). Returns (beta_lo, ok, alloc at
    beta_lo) where ok is False when even beta = floor is infeasible.
    """
    lo = np.full(Us.shape[0], _BETA_FLOOR)
    hi = np.ones(Us.shape[0])
    ok = probe(platform, Us + lo[:, None] * Ud, solver)
    idx = np.flatnonzero(ok)
    for _ in range(_LOCAL_ITERS):
        if idx.size == 0:
            break
        mid = 0.5 * (lo[idx] + hi[idx])
        f = probe(platform, Us[idx] + mid[:, None] * Ud[idx], solver)
        lo[idx] = np.where(f, mid, lo[idx])
        hi[idx] = np.where(f, hi[idx], mid)
    return lo, ok, allocate_robust(platform, Us + lo[:, None] * Ud, solver)


def _row(platform: Platform, Uk: FloatArray, solver: str) -> BatchAllocation | None:
    """One row (1, 6) by ``solver``, else by FALLBACK_SOLVER; None when both fail."""
    for name in dict.fromkeys((solver, FALLBACK_SOLVER)):
        try:
            return allocate_batch(platform, Uk, name)
        except SolverError:
            continue
    return None


def allocate_decided(platform: Platform, U: FloatArray, solver: str) -> BatchAllocation:
    """allocate_batch; a row the chosen solver fails on is allocated by FALLBACK_SOLVER instead.

    The reference SOCP (``solver="socp"``) can stop with a numerical error on a wrench just outside
    𝒰 (on a design at the hover edge: a 1 mN lateral force at full lift); the default solver decides
    it. The result's ``solver`` names both when the fall-back was used ("socp / dual+socp"). Repeated
    rows are allocated once (as in :func:`probe`).

    Raises
    ------
    SolverError
        When both fail on a row (naming its wrench): could not decide.
    """
    if U.shape[0] > 1:  # each distinct wrench once (see probe)
        uniq, inv = unique_rows(U)
        if uniq.shape[0] < U.shape[0]:
            return _rows_of(allocate_decided(platform, uniq, solver), U, inv.reshape(-1))
    try:
        return allocate_batch(platform, U, solver)
    except SolverError:
        pass
    parts = []
    for k in range(U.shape[0]):
        b = _row(platform, U[k : k + 1], solver)
        if b is None:
            names = f"{solver!r} and {FALLBACK_SOLVER!r}"
            raise SolverError(f"allocation of U = {U[k].tolist()} failed with solvers {names}")
        parts.append(b)
    return _stack(U, parts)


def allocate_robust(platform: Platform, U: FloatArray, solver: str) -> BatchAllocation:
    """allocate_batch, else one sample at a time (then FALLBACK_SOLVER); a sample both fail on is infeasible."""
    try:
        return allocate_batch(platform, U, solver)
    except SolverError:
        parts = []
        n = platform.n
        for k in range(U.shape[0]):
            b = _row(platform, U[k : k + 1], solver)
            if b is None:
                z = np.zeros((1, n))
                b = BatchAllocation(
                    U[k : k + 1], np.zeros(1, bool), np.zeros((1, n, 3)), np.full(1, np.inf), z, z, z, solver
                )
            parts.append(b)
        return _stack(U, parts)


def _rows_of(b: BatchAllocation, U: FloatArray, idx: NDArray[np.intp]) -> BatchAllocation:
    """The allocation of ``U`` (m, 6) from that of its distinct rows, ``U = b.U[idx]``."""
    return BatchAllocation(
        U=U,
        feasible=b.feasible[idx],
        Lambda=b.Lambda[idx],
        cost=b.cost[idx],
        thrust_use=b.thrust_use[idx],
        tilt_use=b.tilt_use[idx],
        tilt=b.tilt[idx],
        solver=b.solver,
    )


def _stack(U: FloatArray, parts: list[BatchAllocation]) -> BatchAllocation:
    """One BatchAllocation of per-row ones; ``solver`` lists the distinct solvers used."""
    return BatchAllocation(
        U=U,
        feasible=np.concatenate([b.feasible for b in parts]),
        Lambda=np.concatenate([b.Lambda for b in parts]),
        cost=np.concatenate([b.cost for b in parts]),
        thrust_use=np.concatenate([b.thrust_use for b in parts]),
        tilt_use=np.concatenate([b.tilt_use for b in parts]),
        tilt=np.concatenate([b.tilt for b in parts]),
        solver=" / ".join(dict.fromkeys(b.solver for b in parts)),
    )
