"""min_t beta_max(t) by certified ray shooting (docs/conventions.md §7.2), for :mod:`~smqtool.trajectory.time_scaling`.

At one sample U(beta) = U_static + beta U_dyn, so beta_max(t) is the length
of the ray from U_static(t) (feasible, checked by the caller) in direction
U_dyn(t): :class:`~smqtool.wrenchset.rays.FastRayShooter` brackets it
(certified lower bound: thrusts inside every sector producing a wrench on
the ray; certified upper bound: a supporting hyperplane). Only the samples
that can be the minimum are shot:

1. seed rays on an even subsample; every normal w found gives, through the
   exact support function, an upper bound
   ``beta_max(t) <= (h(w) - w.U_static(t)) / (w.U_dyn(t))`` at *every*
   sample with ``w.U_dyn(t) > 0`` (one matrix product);
2. a few more rays at the samples with the smallest upper bound;
3. one batch allocation at ``beta = p`` (just below the smallest lower bound
   found) over the samples not shot: a feasible sample has
   ``beta_max >= p``; every infeasible one is shot. Feasibility being
   monotone in beta (§7.2), no second round is needed.

The result is ``min_t beta_max`` bracketed to ~1e-9 relative. For rank-5
designs the caller passes the actuated parts (in range(B)), as everywhere in
time scaling; rays leaving range(B), a failed ray (``SolverError``) or a ray
that misses the set return None, and the caller falls back to bisection.

Differences to the paper: none (Section III-B finds the time scale by trial).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from smqtool.errors import SolverError
from smqtool.model.platform import Platform
from smqtool.trajectory.feasibility import probe
from smqtool.wrenchset.rays import FastRayShooter
from smqtool.wrenchset.support import support

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

__all__ = ["BetaMin", "min_beta_rays"]

#: Seed rays on an even subsample of about this many samples.
SEEDS = 48
#: At most this many further rays at the samples with the smallest upper bound ...
REFINE = 16
#: ... stopping after this many in a row that do not lower the minimum.
REFINE_PATIENCE = 3
#: The pruning allocation probes at beta = p (1 - PROBE_RTOL), p the smallest lower bound (off the boundary).
PROBE_RTOL = 1e-9
#: Samples within this (relative) of the minimum tie; the earliest one known to be is reported (the
#: bisection's 1e-6 bracket did the same).
TIE_RTOL = 1e-6


@dataclass(frozen=True)
class BetaMin:
    """Certified bracket of ``min_t beta_max(t)`` over the rows given to :func:`min_beta_rays`.

    Attributes
    ----------
    lo, hi : float
        ``lo <= min_t beta_max(t) <= hi`` [1 = the task as given].
    index : int
        Earliest row known to be within TIE_RTOL of the minimum (a shot ray's lower bound, or an upper
        bound from the normals).
    rays : int
        Rays shot.
    """

    lo: float
    hi: float
    index: int
    rays: int


class _Rays:
    """Shot rays and the upper bounds their normals give at every row.

    Us, Ud (m, 6) are U_static and U_dyn, F_O at x_c [N, N m]; lo, hi, ub (m,) are in beta units
    (inf where unknown); W (m, 6) holds the normal of the ray shot at each row.
    """

    def __init__(self, platform: Platform, Us: FloatArray, Ud: FloatArray) -> None:
        self.platform, self.Us, self.Ud = platform, Us, Ud
        self.nd = np.linalg.norm(Ud, axis=1)
        self.shooter = FastRayShooter(platform)
        m = Us.shape[0]
        self.lo = np.full(m, np.inf)
        self.hi = np.full(m, np.inf)
        self.ub = np.full(m, np.inf)  # upper bound on beta_max from all normals so far
        self.shot = np.zeros(m, dtype=bool)
        self.W = np.zeros((m, 6))  # normal of the ray shot at each row
        self.normals: list[FloatArray] = []

    def shoot(self, k: int, start: FloatArray | None) -> FloatArray | None:
        """Bracket row k (beta units); returns its normal, or None when the ray is unsupported.

        A warm start (``start``, a nearby ray's normal) that fails to close the bracket is retried cold;
        a cold failure raises SolverError.
        """
        u = self.Ud[k] / self.nd[k]
        try:
            b = self.shooter.bracket(self.Us[k], u, start=start)
        except SolverError:
            if start is None:
                raise
            b = self.shooter.bracket(self.Us[k], u)
        if not (np.isfinite(b.lo) and b.lo >= 0.0 and b.hi > 0.0):
            return None  # misses the set, or the direction leaves range(B): not for rays
        self.lo[k], self.hi[k] = b.lo / self.nd[k], b.hi / self.nd[k]
        self.shot[k] = True
        self.W[k] = b.normal
        self.normals.append(b.normal)
        return b.normal

    def update_bounds(self, first: int) -> None:
        """Fold the normals from ``first`` on into the per-row upper bounds (exact support function)."""
        Wn = np.ascontiguousarray(self.normals[first:])
        if Wn.size == 0:
            return
        _fold_bounds(self.Us, self.Ud, self.nd, Wn, np.asarray(support(self.platform, Wn), dtype=float), self.ub)
        np.minimum(self.ub, self.hi, out=self.ub)


@njit(cache=True)
def _fold_bounds(Us: FloatArray, Ud: FloatArray, nd: FloatArray, Wn: FloatArray, h: FloatArray, ub: FloatArray) -> None:
    """``ub[k] = min(ub[k], min_j (h_j - w_j.Us_k) / (w_j.Ud_k))`` over the normals with ``w_j.Ud_k > 0``.

    Us, Ud (m, 6) [N, N m], nd (m,) = |Ud_k|, Wn (j, 6) normals, h (j,) their support values h(w_j).
    Compiled because numpy's small matrix products go through a (shared, threaded) BLAS here.
    """
    m, j = Us.shape[0], Wn.shape[0]
    for a in range(j):
        wn = 0.0
        for c in range(6):
            wn += Wn[a, c] * Wn[a, c]
        wn = np.sqrt(wn)
        for k in range(m):
            den = 0.0
            num = h[a]
            for c in range(6):
                den += Wn[a, c] * Ud[k, c]
                num -= Wn[a, c] * Us[k, c]
            if den > 1e-12 * nd[k] * wn:
                v = num / den
                if v < ub[k]:
                    ub[k] = v


def _seed_and_refine(rays: _Rays) -> bool:
    """Steps 1-2 of the module docstring; False when a ray is unsupported."""
    m = rays.Us.shape[0]
    for k in np.unique(np.linspace(0, m - 1, min(SEEDS, m)).round().astype(int)):
        if rays.shoot(int(k), None) is None:  # seeds are far apart: cold starts
            return False
    rays.update_bounds(0)
    stale = 0
    for _ in range(REFINE):
        cand = np.where(rays.shot, np.inf, rays.ub)
        k = int(np.argmin(cand))
        if not np.isfinite(cand[k]) or stale >= REFINE_PATIENCE:
            break
        best = float(np.min(rays.lo))
        n0 = len(rays.normals)
        done = np.flatnonzero(rays.shot)
        near = int(done[np.argmin(np.abs(done - k))])
        if rays.shoot(k, rays.W[near]) is None:
            return False
        rays.update_bounds(n0)
        stale = stale + 1 if rays.lo[k] >= best else 0
    return True


def min_beta_rays(platform: Platform, Us: FloatArray, Ud: FloatArray, solver: str) -> BetaMin | None:
    """``min_t beta_max(t)`` over the rows by ray shooting (module docstring), or None when rays do not apply.

    Parameters
    ----------
    platform : Platform
    Us, Ud : ndarray, shape (m, 6)
        U_static (feasible at every row) and U_dyn (non-zero at every row), F_O at x_c [N, N m];
        actuated parts for rank-5 designs.
    solver : str
        Allocation solver of the pruning probe.

    Returns
    -------
    BetaMin or None
    """
    rays = _Rays(platform, Us, Ud)
    try:
        if not _seed_and_refine(rays):
            return None
        p = float(np.min(rays.lo)) * (1.0 - PROBE_RTOL)
        rest = np.flatnonzero(~rays.shot & (rays.ub >= p))
        bad = np.flatnonzero(~rays.shot & (rays.ub < p))  # surely below p: shoot without probing
        if rest.size:
            ok = probe(platform, Us[rest] + p * Ud[rest], solver)
            bad = np.union1d(bad, rest[~ok])
        start = None
        for row in bad:
            start = rays.shoot(int(row), start)
            if start is None:
                return None
    except SolverError:
        return None
    lo_min = float(np.min(rays.lo))
    thr = lo_min * (1.0 + TIE_RTOL)
    first = int(np.flatnonzero((rays.shot & (rays.lo <= thr)) | (rays.ub <= thr))[0])
    # rows proved feasible at p by the probe have beta_max >= p
    lo = min(lo_min, p) if rest.size else lo_min
    return BetaMin(lo=lo, hi=float(np.min(rays.hi)), index=first, rays=int(rays.shot.sum()))
