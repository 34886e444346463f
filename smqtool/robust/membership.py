"""Certified membership of many wrenches in the feasible set, cheaply first, then by the allocator.

The robust figures test every vertex's point at a candidate value at once
(:func:`smqtool.robust.figures._min_over_vertices`). Most of those points are well inside the set,
and a cheap **sufficient** certificate proves it without an allocation per row: allocate one base
wrench T0 (the mean of the rows; Lambda0 with ``-B Lambda0 = T0``, corrected by the pseudo-inverse so
that the equation holds to round-off), then every row T has the allocation

    Lambda(T) = Lambda0 + B^+ (T0 - T),     -B Lambda(T) = T    (B of full row rank 6),

and T is in the set when every Lambda_i(T) lies strictly inside its sector K_i (its distance to the
sector's boundary, the closed form of :func:`smqtool.wrenchset.margin.lower_bound`, above a
round-off tolerance). A row that fails this test is not declared outside: it goes to the batch
allocator (:func:`smqtool.allocation.batch.allocate_batch`), whose verdict is final. So the answer
is the allocator's, except that some rows the allocator would have accepted within its tolerance
are accepted here with a strictly feasible allocation.

Where the design's allocator is the dual (every rank-6 bundled design but the S2Q), the certificate
and the dual run in one compiled pass (:func:`smqtool.allocation.kernels.membership.member_rows`):
no Python work per row. :func:`member_status` also reports the rows the dual leaves undecided
(near the boundary) instead of handing them to the SOCP, for callers that settle them with a ray.

Differences to the paper: none (the paper has no batch membership test).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import allocate_batch, choose_solver
from smqtool.allocation.dual import DualAllocator
from smqtool.allocation.kernels.core import INFEASIBLE, OPTIMAL, TOO_LARGE
from smqtool.allocation.kernels.membership import CERTIFIED, MemberData, member_data, member_rows
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["INSIDE", "OUTSIDE", "UNDECIDED", "member_status", "members", "sector_slack"]

#: Rows below which the cheap certificate is not worth its base allocation.
MIN_ROWS = 8
#: Slack required of every thrust, relative to its bound (round-off of the extrapolation).
SLACK_TOL = 1e-9
#: Steps along null(B) from the base allocation towards the sectors' centres.
ALPHAS = (0.0, 0.5, 1.0)
#: Values of :func:`member_status`.
INSIDE, OUTSIDE, UNDECIDED = 1, 0, -1


def sector_slack(platform: Platform, Lam: FloatArray) -> FloatArray:
    """Distance of thrusts Lam (m, n, 3) [N] to the boundaries of their sectors K_i, shape (m, n) (inside: > 0)."""
    nrm = np.linalg.norm(Lam, axis=2)
    ax = np.einsum("mij,ij->mi", Lam, platform.p)
    perp = np.sqrt(np.maximum(nrm**2 - ax**2, 0.0))
    phi = platform.joint_range
    cone = ax * np.sin(phi) - perp * np.cos(phi)
    return np.asarray(np.minimum(cone, platform.max_thrust - nrm), dtype=float)


def members(
    platform: Platform, T: FloatArray, cheap: bool = True, groups: NDArray[np.intp] | None = None
) -> NDArray[np.bool_]:
    """Which rows of T (m, 6) [N, N m] (F_O at x_c) lie in the feasible set of ``platform`` (module docstring).

    ``cheap=False`` skips the cheap certificate (rows known to lie near the boundary, where it proves
    few): the allocator's verdict on every row. ``groups`` (m,) labels rows that are near each other
    (say, one heading each): each group gets its own base wrench (the mean of its rows).
    """
    st = member_status(platform, T, cheap, groups)
    und = np.flatnonzero(st == UNDECIDED)
    if und.size:  # the batch allocator's own hand-over (the SOCP) settles them
        st[und] = np.where(allocate_batch(platform, T[und]).feasible, INSIDE, OUTSIDE)
    return np.asarray(st == INSIDE, dtype=bool)


def member_status(
    platform: Platform, T: FloatArray, cheap: bool = True, groups: NDArray[np.intp] | None = None, block: int = 0
) -> NDArray[np.int8]:
    """:func:`members` without the SOCP: per row of T (m, 6), INSIDE, OUTSIDE or UNDECIDED (int8, (m,)).

    UNDECIDED rows are those the dual allocator could neither allocate nor certify infeasible (near the
    boundary of the set); on a design whose allocator is not the dual, every row is decided (the batch
    allocator's verdict, its hand-overs included). With ``block`` > 0 (dual designs) the rows come in
    consecutive blocks of that many whose only question is "all inside": the rows of a block after one
    that is not inside are not examined (UNDECIDED).
    """
    T = np.ascontiguousarray(T, dtype=float)
    m = T.shape[0]
    k = _basis(platform)
    if k.rec is None:  # not the dual: the certificate in numpy, the batch allocator on the rest
        inside = np.zeros(m, dtype=bool)
        if cheap and m >= MIN_ROWS and k.rank6:
            for rows in _group_rows(m, groups):
                inside[rows] = _cheap(platform, T[rows])
        rest = np.flatnonzero(~inside)
        if rest.size:
            inside[rest] = np.asarray(allocate_batch(platform, T[rest]).feasible, dtype=bool)
        return np.where(inside, INSIDE, OUTSIDE).astype(np.int8)
    label = np.zeros(m, dtype=np.int64)
    parts = _group_rows(m, groups)
    T0 = np.zeros((len(parts), 6))
    use = np.zeros(len(parts), dtype=np.bool_)
    for g, rows in enumerate(parts):
        label[rows] = g
        if rows.size:
            T0[g] = T[rows].mean(axis=0)
        use[g] = cheap and rows.size >= MIN_ROWS and k.rank6
    status = np.empty(m, dtype=np.int64)
    member_rows(T, label, T0, use, int(block), k.rec, status)
    out = np.full(m, UNDECIDED, dtype=np.int8)
    out[(status == CERTIFIED) | (status == OPTIMAL)] = INSIDE
    out[(status == INFEASIBLE) | (status == TOO_LARGE)] = OUTSIDE
    return out


def _group_rows(m: int, groups: NDArray[np.intp] | None) -> list[NDArray[np.intp]]:
    """The row indices of each group (one group of every row when groups is None)."""
    if groups is None:
        return [np.arange(m)]
    _, inv = np.unique(groups, return_inverse=True)
    order = np.argsort(inv, kind="stable")
    cuts = np.flatnonzero(np.diff(inv[order])) + 1
    return list(np.split(order, cuts))


class _Basis:
    """What the certificate needs of a design, computed once: B, its pseudo-inverse, null(B), the sectors' centres
    (rank 6 only), and the compiled pass's record (None when the design's allocator is not the dual)."""

    def __init__(self, platform: Platform) -> None:
        self.platform = platform
        self.B = platform.B
        self.rank6 = platform.actuation.rank == 6
        if self.rank6:
            U, sv, Vt = np.linalg.svd(self.B)
            self.Bp = (Vt[:6].T / sv) @ U.T
            self.N = Vt[6:].T  # (3n, 3n - 6)
        self.Lc = (platform.p * (0.5 * platform.max_thrust)[:, None]).reshape(-1)
        self.tol = SLACK_TOL * platform.max_thrust
        self.rec: MemberData | None = None
        self.no_bases, self.no_Ms = np.zeros((0, 3 * platform.n)), np.zeros((0, 3 * platform.n, 6))
        if choose_solver(platform) == "dual":
            kd = DualAllocator(platform).kernel_data()
            n3 = 3 * platform.n
            Bp, NNt = (self.Bp, self.N @ self.N.T) if self.rank6 else (np.zeros((n3, 6)), np.zeros((n3, n3)))
            self.rec = member_data(
                platform.p, platform.joint_range, platform.max_thrust, self.tol, kd.D, kd.tol, kd.cert_tol, kd.width,
                self.B, Bp, NNt, self.Lc, np.asarray(ALPHAS, dtype=float),
            )  # fmt: skip


_BASES: dict[int, _Basis] = {}


def _basis(platform: Platform) -> _Basis:
    b = _BASES.get(id(platform))
    if b is None or b.platform is not platform:
        if len(_BASES) > 16:
            _BASES.clear()
        b = _BASES[id(platform)] = _Basis(platform)
    return b


def _cheap(platform: Platform, T: FloatArray) -> NDArray[np.bool_]:
    """The sufficient test of the module docstring in numpy (the candidates of :func:`_candidates`): rows proved."""
    k = _basis(platform)
    T0 = T.mean(axis=0)
    bases, Ms = _candidates(k, T0)
    if len(bases) == 0:
        return np.zeros(T.shape[0], dtype=bool)
    inside = _proved(platform, T0 - T, [bases[0]], [Ms[0]], k.tol)  # alpha 0 and the pseudo-inverse on every row
    todo = np.flatnonzero(~inside)
    if todo.size and len(bases) > 1:  # every other candidate at once on the rows the first one left
        inside[todo] = _proved(platform, T0 - T[todo], list(bases[1:]), list(Ms[1:]), k.tol)
    return inside


def _candidates(k: _Basis, T0: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The certificate's candidates for base wrench T0 (6,): allocations (c, 3n) [N] and right inverses (c, 3n, 6).

    The optimal allocation of T0 often leaves a quadrotor at zero thrust (the apex of its sector: no
    slack). ``Lambda0 + alpha N N^T (Lambda_c - Lambda0)`` (N a basis of null(B), Lambda_c every thrust at
    half its bound along its joint axis) allocates T0 as well for every alpha; each is paired with two
    inverses of B (the pseudo-inverse, and one that moves each thrust in proportion to its slack): each
    gives a valid allocation of every row, and any one inside its sectors proves it. The first candidate
    is alpha 0 with the pseudo-inverse; none (c = 0) when T0 itself is not feasible.
    """
    platform = k.platform
    base = allocate_batch(platform, T0[None])
    if not base.feasible[0]:
        return k.no_bases, k.no_Ms
    L0 = base.Lambda[0].reshape(-1)
    L0 = L0 + k.Bp @ (-T0 - k.B @ L0)  # -B L0 = T0 to round-off
    move = k.N @ (k.N.T @ (k.Lc - L0))
    La = L0[None, :] + np.asarray(ALPHAS)[:, None] * move[None, :]  # (a, 3n)
    rho = sector_slack(platform, La.reshape(len(ALPHAS), platform.n, 3))
    bases, Ms = [L0], [k.Bp]
    for j, Mw in enumerate(_weighted_inverses(k.B, rho)):
        for M in (k.Bp, Mw):
            if M is not None and not (j == 0 and M is k.Bp):  # that one is the first (ALPHAS[0] = 0)
                bases.append(La[j])
                Ms.append(M)
    return np.ascontiguousarray(bases, dtype=float), np.ascontiguousarray(Ms, dtype=float)


def _proved(
    platform: Platform, D: FloatArray, bases: list[FloatArray], Ms: list[FloatArray], tol: FloatArray
) -> NDArray[np.bool_]:
    """Rows r of D = T0 - T (m, 6) with some candidate allocation ``bases[c] + Ms[c] D_r`` (3n,) strictly inside
    every sector (slack above tol (n,) [N]), shape (m,)."""
    m, n = D.shape[0], platform.n
    Lam = np.asarray(bases)[:, None, :] + D[None, :, :] @ np.asarray(Ms).transpose(0, 2, 1)  # (c, m, 3n)
    slack = sector_slack(platform, Lam.reshape(len(Ms) * m, n, 3)).reshape(len(Ms), m, n)
    return np.asarray(np.any(np.all(slack > tol, axis=2), axis=0), dtype=bool)


def _weighted_inverses(B: FloatArray, rho: FloatArray) -> list[FloatArray | None]:
    """:func:`_weighted_inverse` of every row of rho (a, n) at once (one stacked factorisation), a list of a."""
    BW = B[None, :, :] * np.repeat(np.maximum(rho, 0.0) ** 2, 3, axis=1)[:, None, :]  # (a, 6, 3n)
    try:
        C = np.linalg.cholesky(BW @ B.T)
    except np.linalg.LinAlgError:  # some row not positive definite: each on its own
        return [_weighted_inverse(B, r) for r in rho]
    d = np.diagonal(C, axis1=1, axis2=2)
    X = np.linalg.solve(C.transpose(0, 2, 1), np.linalg.solve(C, BW))  # G^-1 B Wt, (a, 6, 3n)
    ok = d.min(axis=1) > 1e-6 * d.max(axis=1)  # ill-conditioned: B M = I would not hold to round-off
    return [np.asarray(X[j].T, dtype=float) if ok[j] else None for j in range(len(rho))]


def _weighted_inverse(B: FloatArray, rho: FloatArray) -> FloatArray | None:
    """``M = Wt B^T (B Wt B^T)^-1`` with ``Wt = diag(rho_i^2 I3)``: B M = I, each thrust moved in proportion to
    its slack (a thrust at a limit not at all); None when the thrusts with slack do not span the wrenches."""
    BW = B * np.repeat(np.maximum(rho, 0.0) ** 2, 3)[None, :]
    G = BW @ B.T
    try:
        C = np.linalg.cholesky(G)
    except np.linalg.LinAlgError:
        return None
    d = np.diag(C)
    if d.min() <= 1e-6 * d.max():  # ill-conditioned: B M = I would not hold to round-off
        return None
    X = np.linalg.solve(C.T, np.linalg.solve(C, BW))  # G^-1 B Wt
    return np.asarray(X.T, dtype=float)
