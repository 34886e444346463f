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
(compiled, :mod:`smqtool.allocation.kernels.dual`), after recombining the rows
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
   set (the closed form of ``docs/conventions.md`` Section 3), and reports it as the evidence;
4. wrenches that neither converge nor certify within 60 steps (0-0.5 % of
   wrenches within 1e-7 of the boundary of the feasible set, where the dual
   optimum is huge or not attained) are handed to the SOCP (Clarabel), whose
   multipliers warm-start a second Newton solve that usually finishes the job
   exactly. An SOCP answer that misses the bar of step 2 (also on the cones and
   bounds, ``CONE_TOL`` = 1e-9 N), or a Clarabel failure, is UNDECIDED (not
   feasible, never optimal); the reason says which.

So every feasible answer meets (10) to ``EQ_TOL max(1, |U|_inf)`` and the cones
and bounds to ``CONE_TOL`` (1e-9 each; checked in physical units on every
answer), and verdicts are exact up to that tolerance: a wrench closer than it
to the boundary of the feasible set may be reported either way, or undecided.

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

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.compiled import CompiledAllocator, relabel_socp
from smqtool.allocation.kernels import core
from smqtool.allocation.kernels import dual as K
from smqtool.allocation.kernels.dual_newton import OFF_RANGE_TOL
from smqtool.allocation.kernels.layout import DUAL_INFO
from smqtool.allocation.kernels.record import AllocatorData, dual_data
from smqtool.allocation.result import AllocationResult, AllocationStatus
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["DUAL_CERT_TOL", "DUAL_TOL", "DualAllocator", "pack_dual"]

#: Converged when ``|T (B Lambda + U)|_inf / sc`` is below this (normalised; T from :func:`pack_dual`).
DUAL_TOL = 1e-12
#: Infeasible when a dual iterate separates U from the feasible set by more than this (normalised).
DUAL_CERT_TOL = 1e-9


def pack_dual(platform: Platform) -> tuple[FloatArray, float, FloatArray, FloatArray]:
    """Pack the static data of the dual kernels into one float array (layout in ``kernels.dual``).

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
    act = platform.actuation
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
            [OFF_RANGE_TOL + (sig[r] if r < sig.size else 0.0) * float(np.linalg.norm(platform.max_thrust))],
            [float(np.linalg.norm(platform.max_thrust)) / sc],
            [np.sum(platform.max_thrust), np.sum(np.linalg.norm(platform.d, axis=1) * platform.max_thrust)],
        ]
    )
    return np.ascontiguousarray(D, dtype=float), sc, T, np.ascontiguousarray(Wl[:, r:])


class DualAllocator(CompiledAllocator):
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
        super().__init__(platform, 6 + DUAL_INFO)
        self.tol = float(tol)
        self.D, self.sc, self.T, self.N = pack_dual(platform)
        self._zmap = np.linalg.pinv(self.T.T)  # Clarabel's multipliers y -> kernel dual z = zmap y / sc

    def kernel_data(self) -> AllocatorData:
        """The record of the dual's kernel in the compiled closed loop (cold starts, as :meth:`solve`)."""
        return dual_data(self.D, self.n, self.tol, DUAL_CERT_TOL, self._width)

    def _run_one(self, Uv: FloatArray, out: FloatArray) -> int:
        return K.dual_one(Uv, self.D, self.n, self.tol, DUAL_CERT_TOL, False, out)

    def _run_many(self, W: FloatArray, outs: FloatArray, status: NDArray[np.int64]) -> None:
        run = K.dual_many if W.shape[0] >= core.PARALLEL_MIN else K.dual_rows  # threads only where they pay
        run(W, self.D, self.n, self.tol, DUAL_CERT_TOL, False, outs, status)

    def z_and_margin(self, out: FloatArray) -> tuple[FloatArray, float]:
        """The last dual iterate z (6,) and the certificate margin of a kernel output row."""
        e = self._lay.extra
        return out[e : e + 6], float(out[e + 8])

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

    def _optimal_reason(self, tail: Sequence[float]) -> tuple[str, int]:
        iters = int(tail[6])
        if iters == 0:
            return "unconstrained minimum-norm solution", 0
        return f"dual Newton, {iters} steps", iters

    def _certificate(self, Uv: FloatArray, out: FloatArray) -> str:
        w, gap = self.separation(Uv, *self.z_and_margin(out))
        return (
            f"dual certificate: w.U exceeds the support function h(w) of the feasible set by "
            f"{gap:.3g}, unit w = {np.round(w, 4).tolist()}"
        )

    def _infeasible_reason(self, Uv: FloatArray, st: int, out: FloatArray) -> tuple[str, int]:
        return self._certificate(Uv, out), int(out[self._lay.extra + 6])

    def _polish(self, Uv: FloatArray, r: AllocationResult, why: str) -> AllocationResult | None:
        """Dual Newton warm-started from Clarabel's multipliers: exact, or a certificate that overrides the SOCP.

        Clarabel's multipliers y of (10) map to the kernel's dual variable
        (``y = sc T^T z``), and Newton warm-started there usually converges in a
        few steps to an exact answer (a projection, (10) to 1e-12 sc), or
        certifies infeasibility by more than the kernel's margin. None when neither.
        """
        out = np.empty(self._width)
        e = self._lay.extra
        out[e : e + 6] = self._zmap @ self._socp().last_multipliers / self.sc
        st2 = K.dual_one(Uv, self.D, self.n, self.tol, DUAL_CERT_TOL, True, out)
        if st2 == core.OPTIMAL:
            res = self._result(Uv, st2, out)
            return relabel_socp(Uv, r, f"{why}; socp: {r.reason}, polished by dual Newton from its multipliers", res)
        if st2 == core.INFEASIBLE:
            reason = (
                f"{why}; socp: {r.reason} (violation {r.violation.max():.1e} N), but the {self._certificate(Uv, out)}"
            )
            return self._no_allocation(Uv, AllocationStatus.INFEASIBLE, reason, r.iterations, "socp")
        return None
