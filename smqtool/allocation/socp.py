"""Reference allocator: the SOCP (9)-(12) with cvxpy + Clarabel, built once (DPP).

``min 1/2 |Lambda|^2  s.t.  B Lambda = -U,  |Lambda_i| cos phi_i <= p_i.Lambda_i,
|Lambda_i| <= lambda_bar_i``. The joint cone is written in second-order-cone
form (2), not as the double cone (11) (../shared/NOTES.md, Section 1).
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.result import VIOLATION_TOL, AllocationResult, constraint_violation
from smqtool.errors import SolverError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["SocpAllocator", "cone_constraints"]

_OK = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
_INFEASIBLE = (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE)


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
        SolverError
            When Clarabel ends with a status that is neither a solution nor a
            certificate of infeasibility.
        """
        Uv = np.asarray(U, dtype=float).reshape(6)
        self._U.value = Uv
        try:
            self._prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            raise SolverError(f"Clarabel failed on U={Uv.tolist()}: {exc}") from None
        status = str(self._prob.status)
        iters = int(self._prob.solver_stats.num_iters or 0)
        if status in _INFEASIBLE:
            return AllocationResult.build(self.platform, Uv, None, self.name, status, iters)
        if status not in _OK or self._lam.value is None:
            raise SolverError(f"Clarabel returned status {status!r} on U={Uv.tolist()}")
        L = np.asarray(self._lam.value, dtype=float).reshape(self.platform.n, 3)
        viol = constraint_violation(self.platform, Uv, L)
        if float(viol.max()) > VIOLATION_TOL * max(1.0, float(np.abs(Uv).max())):
            # Inaccurate "solutions" that break the constraints are not solutions.
            return AllocationResult.build(self.platform, Uv, None, self.name, f"{status} (violation {viol.max():.2e})", iters)
        return AllocationResult.build(self.platform, Uv, L, self.name, status, iters)
