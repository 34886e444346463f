"""Queries on the feasible set: membership, margins, and margins inside the force/moment sets.

* **Membership** (Proposition 2): ``U in U`` iff an allocation exists inside
  the cones, decided exactly by the SOCP allocator (cvxpy + Clarabel, built
  once and re-solved per wrench).
* **Wrench margin**: the signed distance from U to the boundary of the
  feasible set (a bracket: :mod:`smqtool.wrenchset.margin`), with wrenches measured as ``z = (u_f, u_tau / L)`` [N]
  (L the characteristic length, as for the hover margin of ``check-design``):
  ``m(U) = min_{|w|=1} h_Z(w) - w.z``, which is the distance to the boundary
  when U is inside and minus the distance to the set when it is outside
  (duality of the support function). For a rank-deficient design the set is
  flat; the minimum is taken inside its (scaled) actuated subspace S and a
  component ``r`` of z off S makes the wrench infeasible with distance
  ``sqrt(r^2 + max(-m_S, 0)^2)`` (Pythagoras).
* **Block margin**: the same signed distance for a point of a 3-D set (force
  or moment set, or a slice), within the set's affine hull, bracketed exactly
  by its inner and outer polytopes: ``m_in(x) <= m(x) <= m_out(x)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull

from smqtool.allocation import allocate
from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.model.platform import Platform
from smqtool.wrenchset.margin import MARGIN_SAMPLES, Margin, scaled_basis, wrench_margin_bracket
from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets
from smqtool.wrenchset.polytopes.polytope import SetApproximation, distance_to_hull, distance_to_polygon

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = [
    "BlockMargin",
    "FeasibleSetSummary",
    "block_margin",
    "classify",
    "contains",
    "summarise",
    "wrench_margin",
]


def contains(platform: Platform, U: ArrayLike, allocator: SocpAllocator | None = None) -> bool:
    """Whether the wrench U (shape (6,), F_O at x_c [N, N m]) is in the feasible set (Proposition 2)."""
    return (allocator or SocpAllocator(platform)).solve(U).feasible


def classify(platform: Platform, U: ArrayLike, progress: Callable[[int], None] | None = None) -> BoolArray:
    """Membership of many wrenches, shape (m,) (one SOCP re-solve each).

    Parameters
    ----------
    platform : Platform
    U : array_like, shape (m, 6)
        Wrenches ``[u_f; u_tau]``, F_O at x_c [N, N m].
    progress : callable, optional
        Called with the number of wrenches done.
    """
    alloc = SocpAllocator(platform)
    U2 = np.atleast_2d(np.asarray(U, dtype=float))
    out = np.zeros(len(U2), dtype=bool)
    for k, u in enumerate(U2):
        out[k] = alloc.solve(u).feasible
        if progress is not None:
            progress(k + 1)
    return out


def wrench_margin(platform: Platform, U: ArrayLike, samples: int = MARGIN_SAMPLES, seed: int = 0) -> Margin:
    """Signed margin of U in the feasible set, scaled metric (module docstring).

    Inside: :func:`smqtool.wrenchset.margin.wrench_margin_bracket` (seeded samples of the
    closed-form support gap, then exact rays alternated with their hit points' normals to a
    stationary point, and a certified lower bound from the allocation of U). Outside: minus
    the certified distance to the set, by the projection SOCP (no sampling).

    Parameters
    ----------
    platform : Platform
    U : array_like, shape (6,)
        Wrench, F_O at x_c [N, N m].
    samples : int
        Random directions for the global stage.
    seed : int
    """
    U0 = np.asarray(U, dtype=float).reshape(6)
    D, Q = scaled_basis(platform)
    Dinv = np.linalg.inv(D)
    z = Dinv @ U0
    off = float(np.linalg.norm(z - Q @ (Q.T @ z)))
    Uin = D @ (Q @ (Q.T @ z))  # the part of U in the actuated subspace
    alloc = allocate(platform, Uin)
    m = wrench_margin_bracket(platform, Uin, alloc.Lambda if alloc.feasible else None, samples=samples, seed=seed)
    if off <= 1e-9 * max(1.0, float(np.linalg.norm(z))):
        return replace(m, off_subspace=off)
    value = -float(np.hypot(off, min(m.value, 0.0)))  # off the actuated subspace: infeasible (Pythagoras)
    return replace(m, value=value, lower=value, off_subspace=off)


@dataclass(frozen=True)
class BlockMargin:
    """Signed margin of a point in a 3-D set, bracketed by its polytopes.

    Attributes
    ----------
    lower, upper : float
        ``m_in(x) <= m(x) <= m_out(x)`` [N or N m]: positive = inside by that
        distance, negative = outside by that distance.
    off_hull : float
        Distance of the point from the set's affine hull (0 for a solid set) [N or N m].
    """

    lower: float
    upper: float
    off_hull: float

    @property
    def inside(self) -> bool:
        """Certainly in the interior (relative interior for a flat set)."""
        return self.lower > 0


def _combine(m: float, off: float, tol: float) -> float:
    return m if off <= tol else -float(np.hypot(off, min(m, 0.0)))


def block_margin(approx: SetApproximation, x: ArrayLike) -> BlockMargin:
    """Signed margin of a point in a force/moment set, bracketed by inner and outer polytopes.

    Parameters
    ----------
    approx : SetApproximation
    x : array_like, shape (3,)
        Point, F_O [N or N m].

    Notes
    -----
    Upper bound: every outer half-space ``w_k.x <= h(w_k)`` has a unit normal and
    exact support value, so ``min_k h(w_k) - w_k.x >= min_w (h(w) - w.x) = m(x)``.
    Lower bound: the same quantity for the inner polytope (``h_in <= h``): the
    smallest facet slack when x is inside it, else minus its exact distance.
    """
    xv = np.asarray(x, dtype=float).reshape(3)
    tol = 1e-9 * max(1.0, approx.diameter)
    dim = approx.dimension
    y = (xv - approx.origin) @ approx.basis
    off = float(np.linalg.norm(xv - approx.origin - approx.basis @ y))
    if dim == 3:
        a_out, b_out = approx.outer.halfspaces[:, :3], approx.outer.halfspaces[:, 3]
        upper = float(np.min(b_out - a_out @ xv))
        a_in, b_in = approx.inner.halfspaces[:, :3], approx.inner.halfspaces[:, 3]
        slack = float(np.min(b_in - a_in @ xv))
        if slack >= 0:
            lower = slack
        else:
            lower = -float(distance_to_hull(xv[None], ConvexHull(approx.inner.vertices))[0][0])
        return BlockMargin(lower=lower, upper=upper, off_hull=0.0)
    if dim == 2:
        n = approx.normal if approx.normal is not None else np.zeros(3)
        rows_out = np.abs(approx.outer.halfspaces[:, :3] @ n) < 0.5
        hs = approx.outer.halfspaces[rows_out]
        xp = approx.origin + approx.basis @ y
        upper = float(np.min(hs[:, 3] - hs[:, :3] @ xp))
        ring = (approx.inner.vertices - approx.origin) @ approx.basis
        e = np.roll(ring, -1, axis=0) - ring
        nrm = np.column_stack([e[:, 1], -e[:, 0]]) / np.linalg.norm(e, axis=1, keepdims=True)
        slack = float(np.min(np.sum((ring - y) * nrm, axis=1)))
        lower = slack if slack >= 0 else -float(distance_to_polygon(y[None], ring)[0])
        return BlockMargin(lower=_combine(lower, off, tol), upper=_combine(upper, off, tol), off_hull=off)
    if dim == 1:
        t = float(y[0])
        lo = float((approx.inner.vertices[0] - approx.origin) @ approx.basis[:, 0])
        hi = float((approx.inner.vertices[1] - approx.origin) @ approx.basis[:, 0])
        m = _combine(min(hi - t, t - lo), off, tol)
        return BlockMargin(lower=m, upper=m, off_hull=off)
    d = -float(np.linalg.norm(xv - approx.origin))
    return BlockMargin(lower=d, upper=d, off_hull=-d)


@dataclass(frozen=True)
class FeasibleSetSummary:
    """What ``smqtool feasible-set compute`` reports about G and the two sets.

    Attributes
    ----------
    sets : FeasibleSets
    G_feasible : bool
        G admits an allocation (Proposition 2, SOCP).
    G_in_interior : bool
        G is feasible with a positive wrench margin: in the interior of U, or
        in its relative interior (inside the actuated subspace) when rank B < 6.
    full_dimensional : bool
        rank B = 6 (U has interior in R^6).
    hover_margin : Margin
        Signed margin of G (scaled wrench metric, module docstring).
    force_margin, moment_margin : BlockMargin
        Margins of G's force in the force set and of G's moment in the moment set.
    """

    sets: FeasibleSets
    G_feasible: bool
    G_in_interior: bool
    full_dimensional: bool
    hover_margin: Margin
    force_margin: BlockMargin
    moment_margin: BlockMargin

    def block_margin(self, block: str) -> BlockMargin:
        """``force_margin`` or ``moment_margin``."""
        return self.force_margin if block == "force" else self.moment_margin


def summarise(platform: Platform, sets: FeasibleSets) -> FeasibleSetSummary:
    """G's feasibility, interior test and margins for a built :class:`FeasibleSets`."""
    G = sets.G
    margin = wrench_margin(platform, G)
    feasible = contains(platform, G)
    return FeasibleSetSummary(
        sets=sets,
        G_feasible=feasible,
        G_in_interior=bool(feasible and margin.value > 0),
        full_dimensional=platform.actuation.rank == 6,
        hover_margin=margin,
        force_margin=block_margin(sets.force, sets.G_block("force")),
        moment_margin=block_margin(sets.moment, sets.G_block("moment")),
    )
