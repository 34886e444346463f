"""The cvxpy SOCP ray shooter and the sampled hover margin: the references of the capability figures.

``check-design`` and the studio compute the figures with
:func:`smqtool.wrenchset.figures.capability` and the fast shooter
(:class:`smqtool.wrenchset.rays.FastRayShooter`); the same function with the
:class:`RayShooter` below (``shooter=RayShooter``, as :func:`reference_capability` does) computes them by
SOCP, which is how the tests check the fast path: one capability path, two shooters. The
definitions are in :mod:`smqtool.wrenchset.figures`.

:func:`hover_margin` is an independent reference of the hover margin: the closed-form support
gap sampled on 20,000 seeded directions and refined by L-BFGS-B, checked by an SOCP ray along
the minimising direction.
"""

from __future__ import annotations

import warnings

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize

from smqtool.allocation.socp_cvxpy import SocpAllocator, cone_constraints
from smqtool.errors import SolverError
from smqtool.model.platform import Platform
from smqtool.wrenchset.figures import Capability
from smqtool.wrenchset.figures import capability as _capability
from smqtool.wrenchset.margin import Margin, scaled_basis
from smqtool.wrenchset.rays import RayBracket
from smqtool.wrenchset.support import support

FloatArray = NDArray[np.float64]

__all__ = ["RayShooter", "hover_margin", "reference_capability"]


class RayShooter:
    """``max t >= 0  s.t.  U0 + t u in U`` as a parametrised SOCP (built once).

    Parameters
    ----------
    platform : Platform

    free : ndarray, shape (6, k), optional
        Wrench directions left free: ``U0 + t dir + free @ s in U`` for some s
        (e.g. the vertical force for the horizontal-force figure).
    """

    def __init__(self, platform: Platform, free: FloatArray | None = None) -> None:
        self.platform = platform
        self._U0 = cp.Parameter(6)
        self._dir = cp.Parameter(6)
        self._t = cp.Variable()
        lam = cp.Variable(3 * platform.n)
        target = self._U0 + self._t * self._dir
        if free is not None:
            target = target + np.asarray(free, dtype=float) @ cp.Variable(np.asarray(free).shape[1])
        self._eq = platform.B @ lam == -target
        cons = [self._eq, self._t >= 0, *cone_constraints(platform, lam)]
        self._prob = cp.Problem(cp.Maximize(self._t), cons)
        #: Interface of the ray shooters (:class:`smqtool.wrenchset.rays.RayShooting`): never hands over.
        self.reference_calls = 0

    def bracket(self, U0: ArrayLike, direction: ArrayLike, start: ArrayLike | None = None) -> RayBracket:
        """The SOCP's ray length as a bracket: ``lo`` its t, ``hi`` the bound of its multipliers' hyperplane.

        ``start`` is ignored (an interior-point solve needs no warm start). The normal is
        ``w = y / (y.u)`` with y the multipliers of the equality (10), so that ``w.u = 1``;
        ``hi = h(w) - w.U0`` with the closed-form support function (``hi = lo`` when y.u = 0).
        """
        t = self(U0, direction)
        if t == float("-inf"):
            return RayBracket(t, t, np.zeros(6), 0)
        y = np.asarray(self._eq.dual_value, dtype=float).reshape(6)
        u = np.asarray(direction, dtype=float).reshape(6)
        if abs(float(y @ u)) <= 1e-12 * max(float(np.linalg.norm(y)), 1e-300) * float(np.linalg.norm(u)):
            return RayBracket(t, t, np.zeros(6), 0)
        w = y / float(y @ u)
        hi = float(support(self.platform, w)) - float(w @ np.asarray(U0, dtype=float).reshape(6))
        return RayBracket(t, max(hi, t), w, 0)

    def __call__(self, U0: ArrayLike, direction: ArrayLike) -> float:
        """Largest t >= 0 with ``U0 + t * direction`` feasible.

        Returns
        -------
        float
            t [unit of U over unit of direction]; -inf when U0 itself is infeasible.

        Raises
        ------
        SolverError
            On any other solver outcome.
        """
        self._U0.value = np.asarray(U0, dtype=float)
        self._dir.value = np.asarray(direction, dtype=float)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # status is checked below
                self._prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            raise SolverError(f"Clarabel failed in ray shooting: {exc}") from None
        st = self._prob.status
        if st in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            return float("-inf")
        if st not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or self._t.value is None:
            raise SolverError(f"ray shooting ended with status {st!r}")
        return float(self._t.value)


def hover_margin(platform: Platform, shooter: RayShooter | None = None, samples: int = 20000, seed: int = 0) -> Margin:
    """Reference hover margin: ``min_{|w|=1} h_U(D^-1 w) - (D^-1 w).G`` over the actuated subspace.

    Sampled on ``samples`` seeded directions with the closed-form support function, refined by
    L-BFGS-B from the 8 best, then checked by SOCP ray shooting along the minimising direction;
    ``value`` is the smaller of the two (both upper bounds of the true margin), ``sampled`` the
    sampled-and-refined minimum, ``ray`` the SOCP ray (NaN outside U), ``stationarity`` their
    difference. No certified lower bound (``lower = -inf``).
    """
    D, Q = scaled_basis(platform)
    Dinv = np.linalg.inv(D)
    G = platform.G()
    Y = np.random.default_rng(seed).standard_normal((samples, Q.shape[1]))

    def f_many(Yb: FloatArray) -> FloatArray:
        Wu = ((Yb / np.linalg.norm(Yb, axis=1, keepdims=True)) @ Q.T) @ Dinv
        return np.asarray(support(platform, Wu) - Wu @ G, dtype=float)

    vals = f_many(Y)
    best_y, best_f = Y[int(np.argmin(vals))], float(vals.min())
    for k in np.argsort(vals)[:8]:
        res = minimize(lambda y: float(f_many(y[None])[0]), Y[k], method="L-BFGS-B")
        if res.fun < best_f:
            best_y, best_f = res.x, float(res.fun)
    w = Q @ (best_y / np.linalg.norm(best_y))
    ray = (shooter or RayShooter(platform))(G, D @ w) if best_f > 0 else float("nan")
    value = min(best_f, ray) if best_f > 0 else best_f
    return Margin(value, float("-inf"), w, float(D[3, 3]), ray, best_f, abs(ray - best_f))


def reference_capability(platform: Platform) -> Capability:
    """Every capability figure by SOCP: :func:`smqtool.wrenchset.figures.capability` with :class:`RayShooter`.

    The hover allocation for the margin's certified lower bound is the cvxpy SOCP's.
    """
    h = SocpAllocator(platform).solve(platform.G())
    return _capability(platform, h.Lambda if h.feasible else None, shooter=RayShooter)
