"""What the loop does with an infeasible commanded wrench: the nearest feasible one (reported).

``min |W (U - U_d)|^2 + eps |Lambda|^2  s.t.  U = -B Lambda, Lambda_i in K_i`` with
``W = diag(1, 1, 1, 1/L, 1/L, 1/L)`` (forces in N, torques over the characteristic
length L), a parametrised SOCP built once. The simulation counts every step
where this policy acts; it is never a silent clip.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.socp_cvxpy import cone_constraints
from smqtool.errors import SolverError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["NearestFeasible", "Projection"]


@dataclass(frozen=True)
class Projection:
    """A feasible replacement for an infeasible wrench.

    Attributes
    ----------
    U : ndarray, shape (6,)
        The feasible wrench used, F_O at x_c [N, N m].
    Lambda : ndarray, shape (n, 3)
        Thrust vectors producing it [N].
    distance : float
        |W (U - U_d)| [N].
    """

    U: FloatArray
    Lambda: FloatArray
    distance: float


class NearestFeasible:
    """Projection of a wrench onto the feasible set 𝒰 in the scaled metric (module docstring).

    Parameters
    ----------
    platform : Platform
    eps : float
        Weight of the minimum-norm tie-break [-].
    """

    def __init__(self, platform: Platform, eps: float = 1e-6) -> None:
        self.platform = platform
        L = platform.characteristic_length
        self._W = np.diag([1.0, 1.0, 1.0, 1 / L, 1 / L, 1 / L])
        self._Ud = cp.Parameter(6)
        self._lam = cp.Variable(3 * platform.n)
        U = -platform.B @ self._lam
        obj = cp.sum_squares(self._W @ (U - self._Ud)) + eps * cp.sum_squares(self._lam)
        self._prob = cp.Problem(cp.Minimize(obj), cone_constraints(platform, self._lam))

    def __call__(self, U_d: ArrayLike) -> Projection:
        """Project ``U_d`` (shape (6,)) onto 𝒰."""
        Ud = np.asarray(U_d, dtype=float)
        self._Ud.value = Ud
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                self._prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            raise SolverError(f"nearest-feasible projection failed: {exc}") from None
        if self._prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or self._lam.value is None:
            raise SolverError(f"nearest-feasible projection ended with status {self._prob.status!r}")
        lam = np.asarray(self._lam.value, dtype=float)
        U = -self.platform.B @ lam
        return Projection(
            U=U, Lambda=lam.reshape(self.platform.n, 3), distance=float(np.linalg.norm(self._W @ (U - Ud)))
        )
