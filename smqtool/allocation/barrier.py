"""Reduced-dimension barrier allocator of the paper (Section IV-B, Eqs. (22)-(26)), rank-6 designs.

Every solution of (10) is ``Lambda = Lambda^dagger + Z gamma`` (22) with
``Lambda^dagger = -B^T (B B^T)^{-1} U`` and Z an orthonormal basis of null(B)
(dimension 3n - 6), so (9)-(12) becomes a problem in gamma alone (23)-(25),
whose cost is ``1/2 |Lambda^dagger|^2 + 1/2 |gamma|^2``. One solve
(compiled with numba, :mod:`smqtool.allocation.kernels.barrier`):

0. If ``gamma = 0`` (the minimum-norm solution) is strictly feasible it is the
   optimum: returned at once (status "unconstrained minimum-norm solution").
1. Active-set step: the limits that ``Lambda^dagger`` breaks are imposed as
   equalities and the KKT system is solved by Newton's method; the result is
   accepted only if it verifies as a KKT point of the convex problem (all
   limits hold, multipliers >= 0, stationarity residual < 1e-12). It is then
   the exact optimum. Otherwise:
2. Phase I (Boyd & Vandenberghe, Convex Optimization, Section 11.4.1):
   minimise t subject to ``f_j(gamma) <= t`` with the convex SOC-form limits
   ``f = cos(phi_i)|Lambda_i| - p_i.Lambda_i`` and ``|Lambda_i| - lambda_bar_i``
   (norms smoothed by ``delta``), from the warm start if that is strictly
   feasible, else from gamma = 0. It stops at the first strictly feasible
   iterate; if the duality bound of a converged centring proves
   ``min_gamma max_j f_j > 2 delta`` the wrench is **infeasible**, and that
   bound (in N) is the evidence in the status.
3. Phase II: Newton centring of ``s/2 |gamma|^2 - sum_i [log(-C_{1,i}) + log(-C_{2,i})]``
   with backtracking line search (26), s from 100 growing by mu = 100, until
   the gap bound ``3n/s < eps``. After each centring the KKT polish of step 1
   is tried with the active set read off the barrier's dual estimates
   ``nu_j = 1/(s (-g_j))``; when it verifies, the exact optimum is returned.

Differences to the paper
------------------------
- The barrier is ``-log(-C_1) - log(-C_2)`` (the paper prints C_1 twice,
  ``docs/conventions.md`` Section 4), and ``-log(-C_1)`` is only used on the right nappe
  ``p_i.Lambda_i > 0`` (the line search rejects points off it), so the cone is
  the SOC form (2), never the double cone (11).
- The gap bound is ``3n/s``, not the paper's ``2n/s``: ``-log(-C_1)`` is the
  logarithmic barrier of a second-order cone, whose degree is 2, so each
  quadrotor contributes 2 + 1. Using 3n keeps the stopping rule a valid bound.
- The barrier alone is eps-suboptimal, so the answer is finished exactly:
  steps 1 and 3 solve the KKT system of an identified active set and accept it
  only after verifying the KKT conditions of the convex problem (on the cone
  surface ``grad(-C_1)`` is a positive multiple of the gradient of the convex
  form ``cos(phi)|Lambda| - p.Lambda``, so the sign test on the multipliers is
  the convex one). On random wrenches of the bundled designs, 38-72% are
  unconstrained (step 0) and of the constrained ones 76-97% end in the
  active-set step, 3-15% in a polish after some barrier centrings and 0-11%
  run the full barrier (step-wise breakdown in the closing note of issue 4).
  So on these designs the paper's barrier method is the robust fallback
  rather than the main path; ``BarrierAllocator(..., exact=False)`` runs it
  alone (tested against the SOCP like the default).
  When no polish verifies (e.g. a quadrotor at the apex of its cone, where
  C_1 is not smooth), the barrier runs to eps = 1e-10 (normalised: forces
  divided by ``sc = max lambda_bar``), a cost at most ``1e-10 sc^2`` N^2 above
  the optimum; strong convexity then bounds the error by ``sc sqrt(2 eps)``
  and on the central path it decays like 1/s (observed <= 3e-6 relative).
- Between centrings a predictor step follows the tangent of the central path
  in 1/s (``d gamma/d(1/s) = s^2 H^-1 gamma``); Newton steps with squared
  decrement < 0.05 skip the Armijo test (the objective is self-concordant, so
  such steps stay in the domain; the domain is still checked).
- Wrenches that Phase I can neither certify strictly feasible nor infeasible
  (within about 2 delta = 2e-5 sc of the boundary of the feasible set, where
  no strictly feasible start may exist, or a Phase I centring that did not
  converge) and the rare solves whose last centring stalls are handed to the
  SOCP (Clarabel), whose answer is polished to a verified KKT point when
  possible; the reason says so and ``solver`` is ``socp``. Barrier answers are
  strictly inside the cones and bounds (or on them to 1e-13 sc after a
  polish); (10) holds to round-off.
- Every answer is checked in physical units before it is called optimal:
  (10) to ``EQ_TOL max(1, |U|_inf)`` and the cones and bounds to ``CONE_TOL``
  (1e-9 each); one that misses them (ill-conditioned B: Lambda^dagger amplifies
  round-off) is handed to the SOCP like a boundary case, and a hand-over that
  neither polishes nor meets them is UNDECIDED. Wrenches beyond any possible
  thrust (``|u_f| > sum lambda_bar_i`` or ``|u_tau| > sum |d_i| lambda_bar_i``)
  are infeasible without a solve, so no square overflows.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.compiled import CompiledAllocator, relabel_socp
from smqtool.allocation.kernels import barrier as K
from smqtool.allocation.kernels import core
from smqtool.allocation.kernels.layout import barrier_extra
from smqtool.allocation.result import AllocationResult, check_wrench
from smqtool.errors import ArgumentError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["BARRIER_EPS", "PHASE1_DELTA", "BarrierAllocator", "pack_platform"]

#: Target duality gap of the barrier method, normalised units (cost / sc^2).
BARRIER_EPS = 1e-10
#: Norm smoothing of Phase I, normalised units (forces / sc).
PHASE1_DELTA = 1e-5


def pack_platform(platform: Platform) -> tuple[FloatArray, float, FloatArray]:
    """Pack the static data the kernels need into one float array (layout in ``kernels.barrier``).

    Returns
    -------
    D : ndarray, shape (len,)
        Packed data.
    sc : float
        Force scale max lambda_bar_i [N].
    Z : ndarray, shape (3n, 3n - 6)
        Orthonormal null(B) basis used.

    Raises
    ------
    ArgumentError
        When rank(B) < 6 (collinear attachment points, Proposition 1): then
        (22) has no 3n-6 dimensional parametrisation and the barrier does not apply.
    """
    act = platform.actuation
    if act.rank != 6:
        raise ArgumentError(
            "solver",
            f"the barrier solver needs a fully actuated design (rank B = 6); {platform.name} has rank {act.rank}",
        )
    B = platform.B
    sc = float(np.max(platform.max_thrust))
    Pd = -B.T @ np.linalg.inv(B @ B.T)
    Z = np.ascontiguousarray(act.internal_forces)
    c = np.cos(platform.joint_range)
    Zi = Z.reshape(platform.n, 3, -1)  # Z_i blocks
    D = np.concatenate(
        [
            (Pd / sc).ravel(),
            Z.ravel(),
            platform.p.ravel(),
            c,
            c * c,
            platform.max_thrust / sc,
            platform.max_thrust,
            platform.joint_range,
            platform.d.ravel(),
            [sc],
            np.einsum("iuj,ium->ijm", Zi, Zi).ravel(),
            np.einsum("iuj,iu->ij", Zi, platform.p).ravel(),
            [np.sum(platform.max_thrust), np.sum(np.linalg.norm(platform.d, axis=1) * platform.max_thrust)],
        ]
    )
    return np.ascontiguousarray(D, dtype=float), sc, Z


class BarrierAllocator(CompiledAllocator):
    """The paper's reduced barrier method (Section IV-B), compiled with numba; rank-6 designs.

    The allocator keeps a deep-interior point of the last solve (its first
    Phase II centre) and starts the next solve from it (warm start), so call
    ``solve`` in loops on one allocator.

    Parameters
    ----------
    platform : Platform
    eps : float
        Target gap, normalised (see :data:`BARRIER_EPS`).
    exact : bool
        True (default): active-set step and KKT polish (exact optimum, fast).
        False: the paper's barrier method alone, eps-suboptimal (for comparison).
    """

    name = "barrier"

    def __init__(self, platform: Platform, eps: float = BARRIER_EPS, exact: bool = True) -> None:
        self.D, self.sc, self.Z = pack_platform(platform)
        super().__init__(platform, barrier_extra.py_func(platform.n))
        self.exact = bool(exact)
        self.k = 3 * self.n - 6
        self.eps = float(eps)
        self._warm = np.zeros(self.k)
        self._g0: FloatArray | None = None

    def solve(self, U: ArrayLike, warm_start: ArrayLike | None = None) -> AllocationResult:
        """Allocate one wrench.

        Parameters
        ----------
        U : array_like, shape (6,)
            Wrench [u_f; u_tau], F_O at the system CoM [N, N m].
        warm_start : array_like, shape (n, 3), optional
            A previous allocation (F_O [N]); its null(B) component starts the
            solve. Default: the allocator's own last interior point.

        Returns
        -------
        AllocationResult
            ``solver`` is ``barrier`` (or ``socp`` for a hand-over, see the module notes).

        Raises
        ------
        ArgumentError
            Wrong shape, NaN or infinite entries.
        """
        Uv = check_wrench(U)
        if warm_start is not None:
            g0 = self.Z.T @ (np.asarray(warm_start, dtype=float).reshape(-1) / self.sc)
        else:
            g0 = self._warm
        out = np.empty(self._width)
        st = K.allocate_one(Uv, self.D, self.n, self.eps, PHASE1_DELTA, g0, out, self.exact)
        return self._result(Uv, st, out)

    def _run_one(self, Uv: FloatArray, out: FloatArray) -> int:
        return int(K.allocate_one(Uv, self.D, self.n, self.eps, PHASE1_DELTA, self._warm, out, self.exact))

    def _run_many(self, W: FloatArray, outs: FloatArray, status: NDArray[np.int64]) -> None:
        K.allocate_many(W, self.D, self.n, self.eps, PHASE1_DELTA, outs, status, self.exact)

    def _result(self, Uv: FloatArray, st: int, out: FloatArray) -> AllocationResult:
        if st == core.OPTIMAL:  # keep its interior point for the next warm start
            e = self._lay.extra
            self._warm = out[e + self.k : e + 2 * self.k]
        return super()._result(Uv, st, out)

    def _optimal_reason(self, tail: Sequence[float]) -> tuple[str, int]:
        info = tail[2 * self.k :]  # iterations, Phase I bound, final s, Phase I iterations, how it ended
        iters = int(info[0])
        if info[4] == 2.0:
            return "active-set step, KKT verified", iters
        if info[4] == 1.0:
            return "barrier + KKT polish, verified", iters
        if iters == 0:
            return "unconstrained minimum-norm solution", iters
        return f"barrier, gap <= {3 * self.n / info[2] * self.sc**2:.1e} N^2", iters

    def _infeasible_reason(self, Uv: FloatArray, st: int, out: FloatArray) -> tuple[str, int]:
        info = out[self._lay.extra + 2 * self.k :].tolist()
        ev = (info[1] - 2 * PHASE1_DELTA) * self.sc
        return f"Phase I: every allocation breaks some limit by >= {ev:.3g} N", int(info[0])

    def _polish(self, Uv: FloatArray, r: AllocationResult, why: str) -> AllocationResult | None:
        """The SOCP answer polished to a verified KKT point that meets the tolerances, or None."""
        out = np.empty(self._width)
        if not K.polish_point(Uv, self.D, self.n, np.ascontiguousarray(r.Lambda_stored.ravel()), out):
            return None
        e = self._lay.extra
        self._warm = out[e + self.k : e + 2 * self.k]  # zeros: no interior point from a polish
        res = self._row_result(Uv, out, out[self._lay.cost :].tolist(), "", 0)
        return relabel_socp(Uv, r, f"{why}; socp: {r.reason}, polished to a verified KKT point", res)
