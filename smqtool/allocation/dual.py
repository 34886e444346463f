"""Allocation (9)-(12) by semismooth Newton on its (at most) 6-dimensional Lagrange dual, any design.

The minimum-norm allocation is the projection of the origin onto the
intersection of the affine set (10) with the product of the sectors
``K_i = {x : p_i.x >= cos(phi_i)|x|, |x| <= lambda_bar_i}`` (the SOC form (2)
of the joint limit and the bound (12)). Dualising only (10), with multiplier
y (6,), the inner minimisation separates per quadrotor and has the closed form
``Lambda_i(y) = P_{K_i}(-B_i^T y)`` (Euclidean projection onto K_i, itself a
closed form: projection onto the cone, then onto the ball). The dual

    max_y  g(y) = y.U - sum_i phi_i(-B_i^T y),   grad g = U + B Lambda(y),

is a smooth concave problem in rank(B) <= 6 unknowns, whatever n is. It is
solved by a regularised semismooth Newton method with Armijo backtracking
(compiled, :mod:`smqtool.allocation._dual_kernel`), after recombining the rows
of (10) with ``T = Sigma_r^-1 W_r^T`` (SVD ``B = W Sigma V^T``) so that the
dual Hessian is the identity wherever every quadrotor is strictly inside its
sector. One solve:

0. rank-5 designs (collinear attachment points, Proposition 1): a wrench with a
   component along null(B^T) (torque about the bar, Eq. (16)) larger than
   1e-9 is infeasible, with that direction as the certificate (as the S2Q
   closed form);
1. starts at the minimum-norm solution ``Lambda^dagger = -B^+ U``;
   when it is inside every K_i the residual is zero and it is returned at once
   (status "unconstrained minimum-norm solution");
2. otherwise takes regularised Newton steps until ``|T (B Lambda + U)|_inf / sc
   <= 1e-12`` (sc = max lambda_bar_i), typically 1-10 steps on the bundled
   designs (a step that no backtracking accepts is recomputed with 1e3 times
   the regularisation: near-singular Hessians at apex and rim quadrotors). The
   answer is then *exactly* inside every cone and bound (it is a projection)
   and minimises the Lagrangian at y, so it is the optimum of (9)-(12) for a
   wrench within the residual of U; (10) is checked in physical units:
   ``|B Lambda + U|_inf <= 1e-9 max(1, |U|_inf)`` (N, N m), else step 4;
3. when U is not feasible, g is unbounded above and the iterates run off along
   a separating direction: the solve stops as soon as ``w = T^T z`` gives a
   supporting hyperplane of the feasible set that U lies beyond,
   ``w.U - h(w) > 1e-9 sc |z|`` with h the support function of the feasible
   set (the closed form of NOTES.md Section 3), and reports it as the evidence;
4. wrenches that neither converge nor certify within 60 steps (0-0.5 % of
   wrenches within 1e-7 of the boundary of the feasible set, where the dual
   optimum is huge or not attained) are handed to the SOCP (Clarabel), whose
   multipliers warm-start a second Newton solve that usually finishes the job
   exactly. An SOCP answer that misses the bar of step 2, or a Clarabel
   failure, counts as infeasible (conservative); the status says which.

So every feasible answer meets (10) to ``1e-9 max(1, |U|_inf)`` and the cones
and bounds to round-off, and verdicts are exact up to that tolerance: a wrench
closer than it to the boundary of the feasible set may be reported either way.

Differences to the paper
------------------------
The paper solves (9)-(12) by a barrier method on the 3n - 6 null-space
coordinates (Section IV-B; :class:`~smqtool.allocation.barrier.BarrierAllocator`).
This solver is not in the paper: it works on the (at most 6) dual coordinates
instead, needs no Phase I and no strictly feasible start, certifies
infeasibility with a separating hyperplane, and handles rank-5 designs too.
It solves the same problem and is checked against the SOCP, the barrier method
and the S2Q closed form in ``tests/allocation/test_dual.py``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation import _dual_kernel as K
from smqtool.allocation._rows import batch_rows, relabel_socp, row_result
from smqtool.allocation.result import AllocationResult
from smqtool.allocation.socp_direct import ClarabelAllocator
from smqtool.errors import SmqError, SolverError
from smqtool.model.actuation import analyse_actuation
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["DUAL_CERT_TOL", "DUAL_TOL", "DualAllocator", "pack_dual"]

#: Converged when ``|T (B Lambda + U)|_inf / sc`` is below this (normalised; T from :func:`pack_dual`).
DUAL_TOL = 1e-12
#: Infeasible when a dual iterate separates U from the feasible set by more than this (normalised).
DUAL_CERT_TOL = 1e-9


def pack_dual(platform: Platform) -> tuple[FloatArray, float, FloatArray, FloatArray]:
    """Pack the static data of the dual kernels into one float array (layout in ``_dual_kernel``).

    Returns
    -------
    D : ndarray, shape (len,)
        Packed data.
    sc : float
        Force scale max lambda_bar_i [N].
    T : ndarray, shape (6, 6)
        ``Sigma_r^-1 W_r^T`` (rows r..5 zero), the row recombination of (10) (SVD ``B = W Sigma V^T``).
    N : ndarray, shape (6, 6 - r)
        Orthonormal basis of null(B^T), the wrench directions no allocation produces.
    """
    act = analyse_actuation(platform)
    r = act.rank
    B = platform.B
    sc = float(np.max(platform.max_thrust))
    Wl, sig, _ = np.linalg.svd(B, full_matrices=True)
    T = np.zeros((6, 6))
    T[:r] = Wl[:, :r].T / sig[:r, None]
    Nm = np.zeros((6, 6))
    Nm[: 6 - r] = Wl[:, r:].T
    Bt = (T @ B).reshape(6, platform.n, 3)
    D = np.concatenate(
        [
            Bt.reshape(6, -1).ravel(),
            (T / sc).ravel(),
            platform.p.ravel(),
            np.cos(platform.joint_range),
            np.sin(platform.joint_range),
            platform.max_thrust / sc,
            platform.max_thrust,
            platform.joint_range,
            platform.d.ravel(),
            [sc],
            np.einsum("aik,bik->iab", Bt, Bt).ravel(),
            Nm.ravel(),
            # |N^T U| a feasible wrench can reach through the singular values dropped by the
            # rank decision (RANK_RTOL), plus the absolute 1e-9 of the S2Q closed form
            [K.OFF_RANGE_TOL + (sig[r] if r < sig.size else 0.0) * float(np.linalg.norm(platform.max_thrust))],
            [float(np.linalg.norm(platform.max_thrust)) / sc],
        ]
    )
    return np.ascontiguousarray(D, dtype=float), sc, T, np.ascontiguousarray(Wl[:, r:])


class DualAllocator:
    """Semismooth Newton on the Lagrange dual of (9)-(12), compiled with numba; any design.

    Every solve starts from the minimum-norm solution (cold starts are cheap:
    most wrenches need 0-7 Newton steps), so results do not depend on call order.

    Parameters
    ----------
    platform : Platform
    tol : float
        Residual tolerance, normalised (see :data:`DUAL_TOL`).
    """

    name = "dual"

    def __init__(self, platform: Platform, tol: float = DUAL_TOL) -> None:
        self.platform = platform
        self.n = platform.n
        self.tol = float(tol)
        self.D, self.sc, self.T, self.N = pack_dual(platform)
        self._zmap = np.linalg.pinv(self.T.T)  # Clarabel's multipliers y -> kernel dual z = zmap y / sc
        self._width = K.dual_out_width(self.n)
        self._names = [q.name for q in platform.quadrotors]
        self._fallback: ClarabelAllocator | None = None

    def _socp(self) -> ClarabelAllocator:
        """The SOCP used for hand-overs, built on first use."""
        if self._fallback is None:
            self._fallback = ClarabelAllocator(self.platform)
        return self._fallback

    def solve(self, U: ArrayLike) -> AllocationResult:
        """Allocate one wrench.

        Parameters
        ----------
        U : array_like, shape (6,)
            Wrench [u_f; u_tau], F_O at the system CoM [N, N m].

        Returns
        -------
        AllocationResult
            ``solver`` is ``dual`` (or ``socp`` for a hand-over, see the module notes).
        """
        Uv = np.array(U, dtype=float).reshape(6)
        vals = Uv.tolist()
        # a finite sum means no NaN/inf (cheaper than np.isfinite); an overflowing sum is checked one by one
        if not math.isfinite(sum(vals)) and not all(map(math.isfinite, vals)):
            raise SmqError(f"wrench contains NaN or infinite values: {vals}")
        out = np.empty(self._width)
        st = K.dual_one(Uv, self.D, self.n, self.tol, DUAL_CERT_TOL, False, out)
        return self._result(Uv, st, out)

    def separation(self, U: FloatArray, z: FloatArray, margin: float) -> tuple[FloatArray, float]:
        """Unit normal w (6,) of a hyperplane separating U from the feasible set, and ``w.U - h(w)``.

        From the kernel's last dual iterate z and its certificate ``margin``
        (``(z.Ut - sum_i lb_i |P_C(v_i)|) / |z|``, normalised); when z = 0, the
        wrench has a component ``N^T U`` along null(B^T), w is along it and h(w) = 0.
        h is the support function of the feasible set; units of w.U are N and N m mixed.
        """
        if not np.any(z):
            w = self.N @ (self.N.T @ (U / float(np.max(np.abs(U)))))
            nw = float(np.linalg.norm(w))
            return w / nw, float(w @ U) / nw
        zs = z / float(np.max(np.abs(z)))  # scaled: |z| may be near the overflow limit for huge U
        w = self.T.T @ zs
        nw = float(np.linalg.norm(w))
        # w.U - h(w) = sc (z.Ut - sum_i lb_i |P_C(v_i)|) = sc margin |z| for w = T^T z; per unit w:
        return w / nw, margin * (float(np.linalg.norm(zs)) / nw) * self.sc

    def _result(self, Uv: FloatArray, st: int, out: FloatArray) -> AllocationResult:
        """Result object from one kernel output row ``out`` (a fresh array: its views are kept)."""
        n = self.n
        N = 3 * n
        o = N + 6
        tail = out[o + 4 * n + 3 :].tolist()  # info (3), cost, flags (2n), count
        iters = int(tail[0])
        if st == K.OPTIMAL:
            status = (
                "optimal (unconstrained minimum-norm solution)"
                if iters == 0
                else f"optimal (dual Newton, {iters} steps)"
            )
            return row_result(Uv, out, o, self._names, self.name, status, iters, tail[3], tail[4 : 4 + 2 * n])
        if st == K.INFEASIBLE:
            w, gap = self.separation(Uv, out[N : N + 6], tail[2])
            status = (
                f"infeasible (dual certificate: w.U exceeds the support function h(w) of the feasible set by "
                f"{gap:.3g}, unit w = {np.round(w, 4).tolist()})"
            )
            return AllocationResult.build(self.platform, Uv, None, self.name, status, iters)
        return self._hand_over(Uv, st)

    def _hand_over(self, Uv: FloatArray, st: int) -> AllocationResult:
        """BOUNDARY / FAILED: solve with the SOCP, then polish its answer by dual Newton; say so.

        Clarabel's multipliers y of (10) map to the kernel's dual variable
        (``y = sc T^T z``), and Newton warm-started there usually converges in a
        few steps to an exact answer (a projection, (10) to 1e-12 sc), or
        certifies infeasibility by more than the kernel's margin, which then
        overrides an "almost solved" SOCP. If Clarabel fails outright (numerical
        error within round-off of the boundary), or its allocation misses (10),
        a cone or a bound by more than ``EQ_TOL max(1, |U|_inf)`` (the bar every
        answer of this solver meets), the wrench is counted infeasible and the
        status says so (conservative, never a silent pass).
        """
        why = (
            "near the boundary of the feasible set, dual Newton undecided" if st == K.BOUNDARY else "dual Newton failed"
        )
        socp = self._socp()
        try:
            r = socp.solve(Uv)
        except SolverError as exc:
            status = f"{why}; socp failed ({exc}); counted infeasible (conservative)"
            return AllocationResult.build(self.platform, Uv, None, "socp", status, 0)
        if not r.feasible:
            return relabel_socp(Uv, r, f"{why}; socp: {r.status}")
        out = np.empty(self._width)
        N = 3 * self.n
        out[N : N + 6] = self._zmap @ socp.last_multipliers / self.sc
        st2 = K.dual_one(Uv, self.D, self.n, self.tol, DUAL_CERT_TOL, True, out)
        if st2 == K.OPTIMAL:
            res = self._result(Uv, st2, out)
            return relabel_socp(Uv, r, f"{why}; socp: {r.status}, polished by dual Newton from its multipliers", res)
        if st2 == K.INFEASIBLE:
            w, gap = self.separation(Uv, out[N : N + 6], float(out[N + 6 + 4 * self.n + 5]))
            status = (
                f"{why}; socp: {r.status} (violation {r.violation.max():.1e} N), but the dual certificate from its "
                f"multipliers separates U by {gap:.3g} (unit w = {np.round(w, 4).tolist()}): infeasible"
            )
            return AllocationResult.build(self.platform, Uv, None, "socp", status, r.iterations)
        bar = K.EQ_TOL * max(1.0, float(np.max(np.abs(Uv))))
        if float(r.violation.max()) > bar:  # the SOCP's best allocation misses U by more than the dual's bar
            status = (
                f"{why}; socp: {r.status} with violation {r.violation.max():.1e} N > {bar:.1e} N: within round-off "
                "of the boundary, counted infeasible (conservative)"
            )
            return AllocationResult.build(self.platform, Uv, None, "socp", status, r.iterations)
        return relabel_socp(Uv, r, f"{why}; socp: {r.status}")

    def solve_batch(self, W: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, int]:
        """Allocate the rows of W (m, 6) [N, N m] in parallel (cold starts).

        Returns ``(feasible, Lambda, cost, tilt, thrust_use, handed)`` as documented in
        :func:`smqtool.allocation._rows.batch_rows`; ``handed`` counts the samples
        the kernel left undecided, which the SOCP solved.
        """
        n = self.n
        m = W.shape[0]
        o = 3 * n + 6
        outs = np.empty((m, self._width))
        status = np.empty(m, dtype=np.int64)
        K.dual_many(W, self.D, n, self.tol, DUAL_CERT_TOL, outs, status)
        return batch_rows(W, outs, status, n, o, o + 4 * n + 6, self._hand_over)
