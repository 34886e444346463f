"""A certified lower bound of the robust hover margin: the smallest margin over many wrenches at once.

Wrenches are measured as ``z = D^-1 U`` in the scaled metric of :mod:`smqtool.wrenchset.margin`. With
thrusts Lambda_i inside their sectors, each sector contains the ball of radius rho_i (the distance of
Lambda_i to the sector's boundary) around Lambda_i, so the set contains the ball of radius
``sigma_min(Q^T D^-1 B diag(rho_i I3))`` around the wrench (:func:`smqtool.wrenchset.margin.lower_bound`).
Here it is computed for every wrench at once (batched SVDs) and at a few allocations of the same
wrench: the optimal one moved along null(B) towards the sectors' centres (``p_i lambda_bar_i / 2``),
which frees a thrust the optimal allocation leaves at zero or at a limit; each is an allocation of
the same wrench (the round-off of the move is subtracted), so each bound is certified, and the
largest is kept. On the bundled designs under ``field-conditions`` the optimal allocation already
gives the largest bound (the move does not tighten it there).

Measured and not used: the inner polytope of the set's support points (a convex hull inside the
set, whose facet distances bound the margin) is tighter at the nominal hover of the S4Q and S6Q with
100 points (about 20 ms), but at the degraded vertices near the boundary it needs 300 points or
more (0.2-0.4 s) to beat this bound.

Differences to the paper: none (the paper has no margin).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from smqtool.model.platform import Platform
from smqtool.robust.membership import sector_slack

FloatArray = NDArray[np.float64]

__all__ = ["margin_lower_bound", "slack_bound"]

#: Steps along null(B) towards the sectors' centres tried by the slack bound.
LOWER_ALPHAS = (0.0, 0.25, 0.5, 0.75, 1.0)


def slack_bound(P: Platform, Lam: FloatArray, D: FloatArray, Q: FloatArray) -> float:
    """The bound of the module docstring over wrenches with allocations Lam (m, n, 3) [N]: the smallest over them.

    Each wrench's bound is the largest over :data:`LOWER_ALPHAS` (and 0), the result the smallest over
    the wrenches. The first alpha (the optimal allocation) is computed at every wrench, the others first
    at the wrench with the smallest first bound, then only at the wrenches whose first bound is below the
    smallest full bound so far (a wrench whose first bound is above it cannot be the minimum: its full
    bound is at least its first). The result is that of every alpha at every wrench.
    """
    m, n = Lam.shape[0], P.n
    B = P.B
    N = np.linalg.svd(B)[2][P.actuation.rank :].T  # (3n, 3n - r)
    L0 = Lam.reshape(m, -1)
    Lc = (P.p * (0.5 * P.max_thrust)[:, None]).reshape(-1)
    A = Q.T @ np.linalg.solve(D, B)  # (r, 3n)

    def bound(L: FloatArray, La: FloatArray) -> FloatArray:
        rho = np.maximum(sector_slack(P, La.reshape(La.shape[0], n, 3)), 0.0)  # (k, n)
        M = A[None, :, :] * np.repeat(rho, 3, axis=1)[:, None, :]
        sig = np.linalg.svd(M, compute_uv=False)[:, -1]
        off = np.linalg.norm(np.linalg.solve(D, B @ (La - L).T), axis=0)  # round-off of the move [N]
        return np.asarray(sig - off, dtype=float)

    first = np.maximum(0.0, bound(L0, L0))
    result, done = np.inf, np.zeros(m, dtype=bool)
    rows = np.argsort(first, kind="stable")[:1]
    while rows.size:
        L = L0[rows]
        move = (Lc[None, :] - L) @ N @ N.T
        best = first[rows]
        for a in LOWER_ALPHAS[1:]:
            best = np.maximum(best, bound(L, L + a * move))
        done[rows] = True
        result = min(result, float(best.min()))
        rows = np.flatnonzero(~done & (first < result))
    return float(result)


def margin_lower_bound(P: Platform, Lam: FloatArray, D: FloatArray, Q: FloatArray) -> float:
    """Certified lower bound of ``min_v margin(W_v)`` for feasible wrenches with allocations Lam (m, n, 3) [N]."""
    return slack_bound(P, Lam, D, Q)
