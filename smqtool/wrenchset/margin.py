"""Signed wrench margin: distance from a wrench to the boundary of the feasible set U, as a bracket.

Wrenches are measured as ``z = (u_f, u_tau / L)`` [N] (L the characteristic
length, RMS of |d_i|). For U0 inside U the margin is

    m(U0) = min_{|w| = 1} h_Z(w) - w.z0  =  min_{|d| = 1} t(d),

the smallest support-function gap (h_Z the support function of the scaled set)
and equally the shortest ray from z0 to the boundary (``t(d)`` the ray length
along the unit scaled direction d). Every direction gives an **upper bound**,
so a sampled minimum can only be too large (issue 14). Here:

1. seeded samples of ``h_Z(w) - w.z0`` (closed form, vectorised) pick starts;
2. from each of the best starts, a fixed-point iteration alternates an exact
   ray (:class:`~smqtool.wrenchset.rays.FastRayShooter`) along d with the
   supporting normal at its hit point, ``d <- normal``; each step gives two
   certified upper bounds (the ray length, and the support gap of the normal),
   and at a fixed point ``d = normal`` the ray's hit point is a boundary point
   whose normal points back at z0: a stationary (KKT) point of the distance,
   certified by ``|t(d) - gap(d)| <= 1e-8 t`` (``stationarity`` below; the rays are exact to 1e-9);
3. a **certified lower bound** from the allocation of U0: with thrusts
   Lambda0_i inside their sectors, each sector contains the ball of radius
   rho_i (distance of Lambda0_i to the sector's boundary) around Lambda0_i, so
   U contains ``U0 - sum_i B_i ball(rho_i)``, hence the scaled ball of radius
   ``sigma_min(D^-1 B diag(rho_i I3))`` (restricted to the actuated subspace).

``value`` is the smallest certified upper bound found (a converged local
minimum: a boundary point at exactly that distance exists); ``lower`` is
never larger than the truth. For a rank-deficient design the set is flat: the
margin is taken inside its (scaled) actuated subspace.

**Outside U** (U0 has no allocation) the margin is minus the distance from z0 to the set,
a convex problem solved exactly: the projection SOCP of
:class:`smqtool.wrenchset.reference.clarabel_socp.Projector`. ``value`` (= ``lower``) is minus the
distance of the nearest feasible point found (accurate to the solver's tolerance, 1e-10 of
the force scale), and ``stationarity`` the gap to the separating hyperplane's bound (0 at the
exact projection). No sampling is involved, so the sign of the margin always agrees with the
allocator's verdict (whose own certificate proves U0 outside). A U0 that the allocator
accepts but a sampled hyperplane or a ray's certificate puts on or beyond the boundary
(round-off at the boundary) has margin 0.

The stopping tests are relative to the design's force scale (the largest thrust bound), so a
design scaled in length, mass or gravity gets the same iterations and a margin scaled by the
same laws.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.model.platform import Platform
from smqtool.wrenchset.rays import FastRayShooter, RayShooting
from smqtool.wrenchset.reference.clarabel_socp import Projector
from smqtool.wrenchset.support import support

FloatArray = NDArray[np.float64]

__all__ = ["MARGIN_SAMPLES", "Margin", "scaled_basis", "wrench_margin_bracket"]

#: Seeded sample directions of the global stage.
MARGIN_SAMPLES = 4000
#: Starts refined by the fixed-point iteration (best distinct samples).
MARGIN_STARTS = 4
#: Fixed-point iterations per start.
MARGIN_ITERS = 25


@dataclass(frozen=True)
class Margin:
    """Bracket of the signed margin of a wrench (module docstring).

    Attributes
    ----------
    value : float
        Smallest certified upper bound found [N, scaled metric]: a boundary point at
        this distance exists. Negative when U0 is outside U: then minus the distance to U
        (the projection's, module docstring).
    lower : float
        Certified lower bound [N]; outside U, equal to ``value``.
    direction : ndarray, shape (6,)
        Unit scaled direction of the nearest boundary point found.
    length : float
        L [m].
    ray : float
        Exact ray length along ``direction`` [N] (equals ``value`` at a converged point;
        NaN when U0 is outside U: there is no ray).
    sampled : float
        Minimum of the samples alone (the old point estimate) [N].
    stationarity : float
        ``|ray - support gap|`` at the reported direction [N]: 0 at a KKT point. Outside U, the
        gap between the projection's distance and its separating hyperplane's bound.
    off_subspace : float
        Component of the scaled wrench outside the actuated subspace [N] (0 for a fully actuated
        design, and for every hover wrench G; :func:`smqtool.wrenchset.queries.wrench_margin`).
    """

    value: float
    lower: float
    direction: FloatArray
    length: float
    ray: float
    sampled: float
    stationarity: float
    off_subspace: float = 0.0


def scaled_basis(platform: Platform) -> tuple[FloatArray, FloatArray]:
    """(D, Q): the scaling ``diag(1, 1, 1, L, L, L)`` and an orthonormal basis (6, r) of ``D^-1 range(B)``."""
    L = platform.characteristic_length
    D = np.diag([1.0, 1.0, 1.0, L, L, L])
    W = np.linalg.svd(platform.B)[0][:, : platform.actuation.rank]
    Q, _ = np.linalg.qr(np.linalg.solve(D, W))
    return D, np.asarray(Q, dtype=float)


def _sector_slack(platform: Platform, Lam: FloatArray) -> FloatArray:
    """Distance of each thrust Lambda_i (n, 3) [N] to the boundary of its sector K_i, shape (n,)."""
    nrm = np.linalg.norm(Lam, axis=1)
    ax = np.sum(Lam * platform.p, axis=1)
    perp = np.sqrt(np.maximum(nrm**2 - ax**2, 0.0))
    phi = platform.joint_range
    cone = ax * np.sin(phi) - perp * np.cos(phi)  # distance to the cone's surface (inside: > 0)
    return np.asarray(np.maximum(np.minimum(cone, platform.max_thrust - nrm), 0.0), dtype=float)


def lower_bound(platform: Platform, Lam: FloatArray, D: FloatArray, Q: FloatArray) -> float:
    """Certified lower bound of the margin from an allocation Lam (n, 3) [N] of U0 (module docstring, 3.)."""
    rho = _sector_slack(platform, Lam)
    M = Q.T @ np.linalg.solve(D, platform.B * np.repeat(rho, 3)[None, :])
    return float(np.linalg.svd(M, compute_uv=False).min()) if M.size else 0.0


def wrench_margin_bracket(
    platform: Platform,
    U0: ArrayLike,
    Lam0: FloatArray | None,
    samples: int = MARGIN_SAMPLES,
    seed: int = 0,
    shooter: RayShooting | None = None,
) -> Margin:
    """Margin bracket of U0 (module docstring).

    Parameters
    ----------
    platform : Platform
    U0 : array_like, shape (6,)
        Wrench, F_O at x_c [N, N m]; assumed in range(B) (the caller handles the off-range part).
    Lam0 : ndarray, shape (n, 3), optional
        A feasible allocation of U0 [N] (for the lower bound); None when U0 is infeasible.
    samples : int
    seed : int
    shooter : RayShooting, optional
        The ray shooter (reused when given; a new :class:`FastRayShooter` otherwise).

    Returns
    -------
    Margin
    """
    U0 = np.asarray(U0, dtype=float).reshape(6)
    D, Q = scaled_basis(platform)
    Dinv = np.linalg.inv(D)
    L = platform.characteristic_length

    def gap(Wd: FloatArray) -> FloatArray:  # unit scaled directions (m, 6) -> support gaps [N]
        Wu = Wd @ Dinv
        return np.asarray(support(platform, Wu) - Wu @ U0, dtype=float)

    Y = np.random.default_rng(seed).standard_normal((samples, Q.shape[1]))
    Wd = (Y / np.linalg.norm(Y, axis=1, keepdims=True)) @ Q.T
    vals = gap(Wd)
    sampled = float(vals.min())
    best_w, best = Wd[int(np.argmin(vals))], sampled
    if Lam0 is None:  # outside U: the certified projection (module docstring)
        pr = Projector(platform)(U0)
        return Margin(-pr.upper, -pr.upper, -pr.normal, L, float("nan"), sampled, pr.upper - pr.lower)
    if sampled <= 0:  # allocated, yet a hyperplane through z0: on the boundary to round-off
        return Margin(0.0, 0.0, best_w, L, 0.0, sampled, 0.0)
    fs = float(np.max(platform.max_thrust))  # the force scale of the relative stopping tests
    shoot = shooter or FastRayShooter(platform)
    ray_best, stat = float("inf"), float("inf")
    for k in _distinct_starts(Wd, vals, MARGIN_STARTS):
        d, warm = Wd[k], None
        for it in range(MARGIN_ITERS):
            # ray in scaled direction d: D d in wrench units; warm from this start's previous ray (d is its normal)
            br = shoot.bracket(U0, D @ d, start=warm)
            warm = br.normal if math.isfinite(br.lo) else None
            t = br.value
            if t == float("-inf"):  # a hyperplane puts U0 beyond the boundary by round-off: on it
                return Margin(0.0, 0.0, d, L, 0.0, sampled, 0.0)
            nd = Q @ (Q.T @ (D @ br.normal))  # w.U = (D w).z: the normal in scaled coordinates
            nd /= np.linalg.norm(nd)
            g = float(gap(nd[None])[0])
            if t < best or g < best:
                best, best_w = (t, d) if t <= g else (g, nd)
            if t < ray_best or (t == ray_best and abs(t - g) < stat):
                ray_best, stat = t, abs(t - g)
            if abs(t - g) <= 1e-8 * max(fs, t) or (it >= 2 and min(t, g) > 1.02 * best):
                break  # stationary, or a start heading for a worse local minimum
            d = nd
    ray_along = shoot(U0, D @ best_w)
    stat_best = abs(ray_along - float(gap(best_w[None])[0]))
    lower = min(lower_bound(platform, Lam0, D, Q), best)
    return Margin(best, lower, best_w, L, ray_along, sampled, stat_best)


def _distinct_starts(Wd: FloatArray, vals: FloatArray, k: int) -> list[int]:
    """Indices of the k best samples at least 0.3 rad apart (so the starts explore different minima)."""
    out: list[int] = []
    for i in np.argsort(vals):
        if all(float(Wd[i] @ Wd[j]) < np.cos(0.3) for j in out):
            out.append(int(i))
        if len(out) == k:
            break
    return out
