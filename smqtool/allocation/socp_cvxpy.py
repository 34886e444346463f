"""Reference allocator: the SOCP (9)-(12) with cvxpy + Clarabel, built once (DPP).

``min 1/2 |Lambda|^2  s.t.  B Lambda = -U,  |Lambda_i| cos phi_i <= p_i.Lambda_i,
|Lambda_i| <= lambda_bar_i``. The joint cone is written in second-order-cone
form (2), not as the double cone (11) (``docs/conventions.md``, Section 1).
A wrench beyond every possible thrust is INFEASIBLE before any solve, with the bound
as its reason (the size pre-check of every solver,
:func:`~smqtool.allocation.socp_clarabel.beyond_thrust_reason`).
"""

from __future__ import annotations

import warnings

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.kernels.record import AllocatorData, no_kernel
from smqtool.allocation.result import (
    VIOLATION_TOL,
    AllocationResult,
    AllocationStatus,
    check_wrench,
    constraint_violation,
)
from smqtool.allocation.socp_clarabel import beyond_thrust_reason, thrust_bounds
from smqtool.errors import SolverError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["SocpAllocator", "cone_constraints"]

_OK = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
_INFEASIBLE = (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE)
_ELASTIC_RHO = 1e6  # [N]: weight ratio of the residual against the cost in the fallback
_OPT, _INF, _UND = AllocationStatus.OPTIMAL, AllocationStatus.INFEASIBLE, AllocationStatus.UNDECIDED


def _word(status: str) -> str:
    """The reason for cvxpy's status word: empty for plain "optimal" / "infeasible", else the word."""
    return "" if status in (cp.OPTIMAL, cp.INFEASIBLE) else status


def cone_constraints(platform: Platform, lam: cp.Variable) -> list[cp.Constraint]:
    """Constraints Lambda_i in K_i (cone (2) and bound (12)) on a (3n,) variable."""
    cons: list[cp.Constraint] = []
    for i in range(platform.n):
        li = lam[3 * i : 3 * i + 3]
        cons.append(cp.SOC(cp.Constant(platform.max_thrust[i]), li))
        cons.append(cp.SOC((platform.p[i] / np.cos(platform.joint_range[i])) @ li, li))
    return cons


class SocpAllocator:
    """Minimum-norm allocation (9)-(12) as an SOCP, built once and re-solved per wrench.

    Parameters
    ----------
    platform : Platform
    """

    name = "socp"

    def __init__(self, platform: Platform) -> None:
        self.platform = platform
        n = platform.n
        self._U = cp.Parameter(6, name="U")
        self._lam = cp.Variable(3 * n, name="Lambda")
        cons = [platform.B @ self._lam == -self._U, *cone_constraints(platform, self._lam)]
        self._prob = cp.Problem(cp.Minimize(0.5 * cp.sum_squares(self._lam)), cons)
        # Fallback for wrenches on (or numerically at) the boundary of the feasible set, where
        # the equality-constrained problem has no strictly feasible point and interior-point
        # methods may stall: an elastic form with an exact l2 penalty, which always has one.
        self._s = cp.Variable(nonneg=True)
        elastic = [cp.SOC(self._s, platform.B @ self._lam + self._U), *cone_constraints(platform, self._lam)]
        self._elastic = cp.Problem(cp.Minimize(0.5 * cp.sum_squares(self._lam) / _ELASTIC_RHO + self._s), elastic)
        self._bounds = thrust_bounds(platform)

    def kernel_data(self) -> AllocatorData:
        """No kernel in the compiled closed loop: every command comes to :meth:`solve`."""
        return no_kernel(self.platform.n)

    def solve(self, U: ArrayLike) -> AllocationResult:
        """Allocate one wrench.

        Parameters
        ----------
        U : array_like, shape (6,)
            Wrench [u_f; u_tau], F_O at the system CoM [N, N m].

        Returns
        -------
        AllocationResult

        Raises
        ------
        ArgumentError
            Wrong shape, NaN or infinite entries.
        SolverError
            When Clarabel ends with a status that is neither a solution nor a
            certificate of infeasibility.
        """
        Uv = check_wrench(U)
        too_large = beyond_thrust_reason(Uv, *self._bounds)
        if too_large is not None:
            return AllocationResult.build(self.platform, Uv, None, self.name, _INF, too_large, 0)
        self._U.value = Uv
        try:
            with warnings.catch_warnings():
                # "Solution may be inaccurate": the status is checked and the constraints verified below.
                warnings.simplefilter("ignore", UserWarning)
                self._prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            return self._solve_elastic(Uv)
        status = str(self._prob.status)
        iters = int(self._prob.solver_stats.num_iters or 0)
        if status in _INFEASIBLE:
            return AllocationResult.build(self.platform, Uv, None, self.name, _INF, _word(status), iters)
        if status not in _OK or self._lam.value is None:
            raise SolverError(f"Clarabel returned status {status!r} on U={Uv.tolist()}")
        L = np.asarray(self._lam.value, dtype=float).reshape(self.platform.n, 3)
        viol = constraint_violation(self.platform, Uv, L)
        if not float(viol.max()) <= VIOLATION_TOL * max(1.0, float(np.abs(Uv).max())):
            # Inaccurate "solutions" that break the constraints are not solutions.
            reason = f"{status}, but the allocation violates the limits by {viol.max():.2e} N"
            return AllocationResult.build(self.platform, Uv, None, self.name, _UND, reason, iters)
        return AllocationResult.build(self.platform, Uv, L, self.name, _OPT, _word(status), iters)

    def _solve_elastic(self, Uv: FloatArray) -> AllocationResult:
        """Decide a boundary case with the elastic problem; see ``__init__``."""
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                self._elastic.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            raise SolverError(f"Clarabel failed on U={Uv.tolist()} (also in elastic form): {exc}") from None
        if self._elastic.status not in _OK or self._lam.value is None or self._s.value is None:
            raise SolverError(f"elastic allocation ended with status {self._elastic.status!r} on U={Uv.tolist()}")
        L = np.asarray(self._lam.value, dtype=float).reshape(self.platform.n, 3)
        viol = constraint_violation(self.platform, Uv, L)
        iters = int(self._elastic.solver_stats.num_iters or 0)
        if not float(viol.max()) <= VIOLATION_TOL * max(1.0, float(np.abs(Uv).max())):
            reason = f"elastic residual {float(self._s.value):.2e} N"
            return AllocationResult.build(self.platform, Uv, None, self.name, _INF, reason, iters)
        return AllocationResult.build(self.platform, Uv, L, self.name, _OPT, "boundary, elastic form", iters)
