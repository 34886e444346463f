"""The allocation SOCP (9)-(12) through Clarabel's own Python API, matrices built once.

Same problem as :class:`~smqtool.allocation.socp_cvxpy.SocpAllocator` without the
cvxpy layer: Clarabel solves ``min 1/2 x^T P x + q^T x  s.t.  A x + s = b,
s in cones`` with ``x = Lambda`` (3n,), ``P = I``, ``q = 0`` and

- the zero cone (6 rows): ``B Lambda = -U`` (Eq. (10));
- per quadrotor, a 4-row second-order cone ``(lambda_bar_i, Lambda_i)`` (Eq. (12));
- per quadrotor, a 4-row second-order cone ``(p_i.Lambda_i / cos phi_i, Lambda_i)``,
  the joint limit in SOC form (2) (never the double cone (11), ``docs/conventions.md`` Section 1).

Only ``b`` depends on U; it is updated in place (``solver.update(b=...)``), so
a call costs one interior-point solve and no model building. This is the
benchmark baseline "Clarabel's own API" and the fallback of the compiled solvers.

Before any solve, a wrench beyond every possible thrust is INFEASIBLE by size alone,
with the bound as its reason: the compiled solvers' pre-check
(:func:`~smqtool.allocation.kernels.core.beyond_thrust`, bounds from
:func:`thrust_bounds`, words from :func:`beyond_thrust_reason`). Without it Clarabel
ends a wrench of 1e308 components with ``NumericalError`` (could not decide).
"""

from __future__ import annotations

import clarabel
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.kernels.core import beyond_thrust
from smqtool.allocation.kernels.record import AllocatorData, no_kernel
from smqtool.allocation.result import (
    VIOLATION_TOL,
    AllocationResult,
    AllocationStatus,
    check_wrench,
    constraint_violation,
)
from smqtool.errors import SolverError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["ClarabelAllocator", "beyond_thrust_reason", "thrust_bounds"]

_SOLVED = {"Solved", "AlmostSolved"}

_INFEASIBLE = {"PrimalInfeasible", "AlmostPrimalInfeasible"}


def thrust_bounds(platform: Platform) -> tuple[float, float]:
    """Bounds of every allocation's wrench: ``sum lambda_bar_i`` [N] and ``sum |d_i| lambda_bar_i`` [N m].

    ``|u_f|_inf <= |sum_i Lambda_i| <= sum_i lambda_bar_i`` and likewise for the torque
    about x_c (d_i, F_O [m]); a wrench beyond either is infeasible whatever the cones.
    """
    fmax = float(np.sum(platform.max_thrust))
    tmax = float(np.sum(np.linalg.norm(platform.d, axis=1) * platform.max_thrust))
    return fmax, tmax


def beyond_thrust_reason(U: FloatArray, fmax: float, tmax: float) -> str | None:
    """The reason a wrench U (6,) is infeasible by size alone, or None when it is not.

    Parameters
    ----------
    U : ndarray, shape (6,)
        Wrench [u_f; u_tau], F_O at x_c [N, N m], finite.
    fmax, tmax : float
        :func:`thrust_bounds` [N], [N m].

    Returns
    -------
    str or None
        Which bound the wrench exceeds, with both figures; None when
        :func:`~smqtool.allocation.kernels.core.beyond_thrust` does not hold.
    """
    if not beyond_thrust(np.ascontiguousarray(U, dtype=np.float64), fmax, tmax):  # one compiled signature
        return None
    fu, tu = float(np.max(np.abs(U[:3]))), float(np.max(np.abs(U[3:])))
    if fu > fmax:
        return f"|u_f|_inf = {fu:.3g} N exceeds the total thrust sum lambda_bar_i = {fmax:.4g} N"
    return f"|u_tau|_inf = {tu:.3g} N m exceeds sum |d_i| lambda_bar_i = {tmax:.4g} N m"


class ClarabelAllocator:
    """Minimum-norm allocation (9)-(12) with Clarabel's native API, built once.

    Parameters
    ----------
    platform : Platform
    tol : float, optional
        Clarabel's ``tol_gap_abs``, ``tol_gap_rel`` and ``tol_feas`` (default
        1e-10, tighter than Clarabel's 1e-8 so that it can serve as a reference
        to 1e-6 in Lambda).
    """

    name = "socp"

    def __init__(self, platform: Platform, tol: float = 1e-10) -> None:
        self.platform = platform
        n = platform.n
        N = 3 * n
        rows = 6 + 8 * n
        A = np.zeros((rows, N))
        b = np.zeros(rows)
        A[:6] = platform.B
        c = np.cos(platform.joint_range)
        for i in range(n):
            r = 6 + 8 * i
            # ball: s = (lambda_bar, Lambda_i) = b - A x
            b[r] = platform.max_thrust[i]
            A[r + 1 : r + 4, 3 * i : 3 * i + 3] = -np.eye(3)
            # joint cone: s = (p.Lambda_i / cos phi, Lambda_i)
            A[r + 4, 3 * i : 3 * i + 3] = -platform.p[i] / c[i]
            A[r + 5 : r + 8, 3 * i : 3 * i + 3] = -np.eye(3)
        self._b = b
        cones = [clarabel.ZeroConeT(6)] + [clarabel.SecondOrderConeT(4)] * (2 * n)
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.presolve_enable = False  # keeps the data updatable
        settings.tol_gap_abs = tol
        settings.tol_gap_rel = tol
        settings.tol_feas = tol
        P = sp.triu(sp.identity(N, format="csc"), format="csc")
        self._solver = clarabel.DefaultSolver(P, np.zeros(N), sp.csc_matrix(A), b.copy(), cones, settings)
        #: Bounds of the size pre-check (:func:`thrust_bounds`) [N], [N m].
        self.fmax, self.tmax = thrust_bounds(platform)
        #: Multipliers y (6,) of (10) from the last solve that returned an allocation (zeros before):
        #: the KKT point satisfies ``Lambda + B^T y + (cone terms) = 0``.
        self.last_multipliers = np.zeros(6)

    def kernel_data(self) -> AllocatorData:
        """No kernel in the compiled closed loop: every command comes to :meth:`solve`."""
        return no_kernel(self.platform.n)

    def solve(self, U: ArrayLike) -> AllocationResult:
        """Allocate one wrench U, shape (6,), F_O at x_c [N, N m].

        Returns
        -------
        AllocationResult
            OPTIMAL (reason: Clarabel's word), INFEASIBLE (Clarabel's certificate, or the
            size pre-check: no solve, 0 iterations) or UNDECIDED (a "solution" that violates
            (10)-(12) by more than ``VIOLATION_TOL``).

        Raises
        ------
        ArgumentError
            Wrong shape, NaN or infinite entries.
        SolverError
            When Clarabel ends with neither a solution nor an infeasibility certificate.
        """
        Uv = check_wrench(U)
        too_large = beyond_thrust_reason(Uv, self.fmax, self.tmax)
        if too_large is not None:
            return AllocationResult.build(self.platform, Uv, None, self.name, AllocationStatus.INFEASIBLE, too_large, 0)
        self._b[:6] = -Uv
        self._solver.update(b=self._b)
        sol = self._solver.solve()
        status = str(sol.status)
        iters = int(sol.iterations)
        if status in _INFEASIBLE:
            return AllocationResult.build(
                self.platform, Uv, None, self.name, AllocationStatus.INFEASIBLE, f"Clarabel: {status}", iters
            )
        if status not in _SOLVED:
            raise SolverError(f"Clarabel returned status {status!r} on U={Uv.tolist()}")
        L = np.asarray(sol.x, dtype=float).reshape(self.platform.n, 3)
        viol = constraint_violation(self.platform, Uv, L)
        if not float(viol.max()) <= VIOLATION_TOL * max(1.0, float(np.abs(Uv).max())):
            reason = f"Clarabel: {status}, but its allocation violates the limits by {viol.max():.2e} N"
            return AllocationResult.build(self.platform, Uv, None, self.name, AllocationStatus.UNDECIDED, reason, iters)
        self.last_multipliers = np.array(sol.z[:6], dtype=float)
        return AllocationResult.build(self.platform, Uv, L, self.name, AllocationStatus.OPTIMAL, status, iters)

    def solve_raw(self, U: FloatArray) -> tuple[str, FloatArray]:
        """Status and raw x (3n,) for one wrench, without building a result (benchmarks)."""
        self._b[:6] = -U
        self._solver.update(b=self._b)
        sol = self._solver.solve()
        return str(sol.status), np.asarray(sol.x)
