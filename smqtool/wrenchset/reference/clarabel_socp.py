"""The reference SOCPs of the wrench set through Clarabel's own API: ray length and projection.

Both problems are posed in **normalised units**, the same the fast path uses
(:mod:`smqtool.wrenchset.rays`): wrenches as ``z = D^-1 U / sc`` with
``D = diag(1, 1, 1, L, L, L)`` (L the characteristic length, RMS of |d_i|) and
``sc`` the largest thrust bound, so every tolerance below is relative to the
design's own force and length scales (a design scaled in length, mass or gravity
gives the same problem, to round-off). Thrusts ``x_i = Lambda_i / sc`` lie in the
sectors K_i (2), (12), written as two second-order cones each (never the double
cone (11), ``docs/conventions.md`` Section 1), as in
:class:`smqtool.allocation.socp_clarabel.ClarabelAllocator`.

* :class:`ClarabelRay`: ``max t >= 0`` with ``U0 + t u (+ F s)`` in U, the fall-back of
  :class:`~smqtool.wrenchset.rays.FastRayShooter` when its Newton continuation cannot close
  a bracket. The answer is bracketed: ``lo`` is Clarabel's t (its allocation is checked to
  ``VIOLATION_TOL``), ``hi`` the exact support-function bound of the hyperplane given by the
  multipliers of the equality rows.
* :class:`Projector`: the distance from a wrench to U in the scaled metric
  ``|(u_f, u_tau / L)|`` (the signed margin outside U), ``min |z(Lambda) - z0|``. Its
  certificate is a bracket: the thrusts, projected exactly into their sectors, give a feasible
  point and so an upper bound; the unit direction from that point to z0 is a separating
  hyperplane, whose gap ``w.z0 - h_Z(w)`` (closed-form support function) is a lower bound.
  At the optimum the two agree.

The matrices are built once per platform; a call updates ``b`` only (one interior-point solve).
"""

from __future__ import annotations

from dataclasses import dataclass

import clarabel
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.result import VIOLATION_TOL
from smqtool.errors import SolverError
from smqtool.model.platform import Platform
from smqtool.wrenchset.support import support

FloatArray = NDArray[np.float64]

__all__ = ["ClarabelRay", "Projection", "Projector", "normalisation", "project_sectors"]

_SOLVED = {"Solved", "AlmostSolved"}
_INFEASIBLE = {"PrimalInfeasible", "AlmostPrimalInfeasible"}
#: Clarabel's gap and feasibility tolerances (normalised units; its default is 1e-8).
_TOL = 1e-10


def normalisation(platform: Platform) -> tuple[FloatArray, float]:
    """``(d, sc)``: the diagonal of D (6,) [1 or m] and the force scale sc = max lambda_bar_i [N]."""
    L = max(float(platform.characteristic_length), 1e-300)
    return np.array([1.0, 1.0, 1.0, L, L, L]), float(np.max(platform.max_thrust))


def project_sectors(platform: Platform, X: FloatArray, scale: float = 1.0) -> FloatArray:
    """Exact projection of each thrust X_i (n, 3) onto its sector K_i (bounds ``lambda_bar / scale``).

    The projection onto a cone intersected with a ball about its apex is the projection onto
    the cone followed by the projection onto the ball.
    """
    P = platform.p
    phi = platform.joint_range
    c, s = np.cos(phi), np.sin(phi)
    ax = np.sum(X * P, axis=1)
    perp_v = X - ax[:, None] * P
    perp = np.linalg.norm(perp_v, axis=1)
    Y = X.copy()
    outside = perp * c > ax * s  # beyond the cone's surface
    polar = outside & (ax * c + perp * s <= 0)  # in the polar cone: projects to the apex
    side = outside & ~polar
    if np.any(side):  # onto the generator in the plane of p and x
        a = ax[side] * c[side] + perp[side] * s[side]  # x.g, g the unit generator
        u = perp_v[side] / np.maximum(perp[side], 1e-300)[:, None]
        Y[side] = a[:, None] * (P[side] * c[side][:, None] + u * s[side][:, None])
    Y[polar] = 0.0
    nrm = np.linalg.norm(Y, axis=1)
    lb = platform.max_thrust / scale
    big = nrm > lb
    Y[big] *= (lb[big] / nrm[big])[:, None]
    return Y


def _sector_rows(platform: Platform, ncols: int, sc: float) -> tuple[FloatArray, FloatArray]:
    """Rows ``(A, b)`` of the 2n four-row second-order cones of the sectors (thrust columns first)."""
    n = platform.n
    A = np.zeros((8 * n, ncols))
    b = np.zeros(8 * n)
    c = np.cos(platform.joint_range)
    for i in range(n):
        r = 8 * i
        b[r] = platform.max_thrust[i] / sc  # ball: (lambda_bar_i, x_i)
        A[r + 1 : r + 4, 3 * i : 3 * i + 3] = -np.eye(3)
        A[r + 4, 3 * i : 3 * i + 3] = -platform.p[i] / c[i]  # cone: (p.x_i / cos phi_i, x_i)
        A[r + 5 : r + 8, 3 * i : 3 * i + 3] = -np.eye(3)
    return A, b


def _solver(P: FloatArray, q: FloatArray, A: FloatArray, b: FloatArray, cones: list) -> clarabel.DefaultSolver:
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.presolve_enable = False  # keeps b updatable
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = _TOL
    settings.max_iter = 200
    return clarabel.DefaultSolver(sp.csc_matrix(P), q, sp.csc_matrix(A), b, cones, settings)


class ClarabelRay:
    """``max t >= 0  s.t.  U0 + t u + F s = -B Lambda``, Lambda_i in K_i (module docstring), built once.

    Parameters
    ----------
    platform : Platform
    free : ndarray, shape (6, j), optional
        Free wrench directions F (e.g. the vertical force of the horizontal-force figure).
    """

    def __init__(self, platform: Platform, free: ArrayLike | None = None) -> None:
        self.platform = platform
        self._d, self._sc = normalisation(platform)
        F = np.zeros((6, 0)) if free is None else np.asarray(free, dtype=float).reshape(6, -1)
        n3, j = 3 * platform.n, F.shape[1]
        self._n3, self._j = n3, j
        ncols = n3 + 1 + j
        Bn = platform.B / self._d[:, None]
        Ac, bc = _sector_rows(platform, ncols, self._sc)
        self._A = np.vstack([np.zeros((6, ncols)), np.eye(1, ncols, n3) * -1.0, Ac])
        self._A[:6, :n3] = Bn
        self._A[:6, n3 + 1 :] = F / self._d[:, None]
        self._b = np.concatenate([np.zeros(7), bc])
        self._cones = [clarabel.ZeroConeT(6), clarabel.NonnegativeConeT(1)]
        self._cones += [clarabel.SecondOrderConeT(4)] * (2 * platform.n)
        self._q = -np.eye(1, ncols, n3).ravel()

    def bracket(self, U0: ArrayLike, direction: ArrayLike) -> tuple[float, float, FloatArray, str]:
        """``(lo, hi, w, status)`` of the ray length [unit of U over unit of direction].

        ``lo = hi = -inf`` when no ``t >= 0`` is feasible; w (6,) is the hyperplane normal behind
        ``hi`` in wrench coordinates (``w.direction = 1``; zeros when there is none).

        Raises
        ------
        SolverError
            When Clarabel ends with neither a solution nor an infeasibility certificate, or its
            solution violates the limits (the status is in the message).
        """
        d, sc = self._d, self._sc
        u = np.asarray(direction, dtype=float).reshape(6) / d
        nu = float(np.linalg.norm(u))
        A = self._A.copy()
        A[:6, self._n3] = u / nu
        b = self._b.copy()
        b[:6] = -np.asarray(U0, dtype=float).reshape(6) / d / sc
        sol = _solver(np.zeros((A.shape[1],) * 2), self._q, A, b, self._cones).solve()
        status = str(sol.status)
        if status in _INFEASIBLE:
            return float("-inf"), float("-inf"), np.zeros(6), status
        if status not in _SOLVED:
            raise SolverError(f"reference ray (Clarabel) ended with status {status!r}")
        x = np.asarray(sol.x, dtype=float)
        viol = float(np.max(np.abs(A[:6] @ x - b[:6])))
        if not viol <= VIOLATION_TOL:
            raise SolverError(f"reference ray (Clarabel): status {status!r} but (10) is violated by {viol:.2e}")
        t = max(float(x[self._n3]), 0.0)
        y = np.asarray(sol.z[:6], dtype=float)
        scale = float(y @ (u / nu))
        w = np.zeros(6)
        hi = float("inf")
        if scale > 0:
            wn = y / scale  # w.u_n = 1 in normalised units
            w = wn / d / nu  # wrench coordinates, w.direction = 1
            hi = float(support(self.platform, w)) - float(w @ np.asarray(U0, dtype=float).reshape(6))
        return t * sc / nu, max(hi, t * sc / nu), w, status


@dataclass(frozen=True)
class Projection:
    """Distance from a wrench to U in the scaled metric, certified by a bracket (module docstring).

    Attributes
    ----------
    lower, upper : float
        ``lower <= distance <= upper`` [N, scaled metric ``|(u_f, u_tau / L)|``]. ``upper``, the
        distance of a feasible point, is accurate to the solver's tolerance (1e-10 of the force
        scale); ``lower`` (the separating hyperplane's gap, certified by the closed-form support
        function) agrees with it to first order in the hyperplane's error, and is negative when
        the wrench is within round-off of U.
    point : ndarray, shape (6,)
        A feasible wrench at distance ``upper`` (F_O at x_c) [N, N m].
    normal : ndarray, shape (6,)
        Unit scaled direction w of the separating hyperplane (from the point towards U0):
        ``w.z0 - h_Z(w) = lower``.
    status : str
        Clarabel's status.
    """

    lower: float
    upper: float
    point: FloatArray
    normal: FloatArray
    status: str


class Projector:
    """``min |z(Lambda) - z0|`` over the feasible set (module docstring), built once per platform."""

    def __init__(self, platform: Platform) -> None:
        self.platform = platform
        self._d, self._sc = normalisation(platform)
        n3 = 3 * platform.n
        ncols = n3 + 7  # x, r, e (6)
        self._n3 = n3
        Ac, bc = _sector_rows(platform, ncols, self._sc)
        A = np.zeros((6 + 7 + Ac.shape[0], ncols))
        A[:6, :n3] = platform.B / self._d[:, None]  # -z(x) ... : D^-1 B x + e = -z0
        A[:6, n3 + 1 :] = np.eye(6)
        A[6:13, n3:] = -np.eye(7)  # (r, e) in the second-order cone
        A[13:] = Ac
        self._b = np.concatenate([np.zeros(13), bc])
        cones = [clarabel.ZeroConeT(6), clarabel.SecondOrderConeT(7)] + [clarabel.SecondOrderConeT(4)] * (
            2 * platform.n
        )
        q = np.zeros(ncols)
        q[n3] = 1.0
        self._solver = _solver(np.zeros((ncols, ncols)), q, A, self._b.copy(), cones)

    def __call__(self, U0: ArrayLike) -> Projection:
        """Certified distance of the wrench U0 (6,), F_O at x_c [N, N m], to U.

        Raises
        ------
        SolverError
            Clarabel did not solve the projection, or its bracket is inconsistent.
        """
        p = self.platform
        d, sc = self._d, self._sc
        U0v = np.asarray(U0, dtype=float).reshape(6)
        far = self._far(U0v)
        if far is not None:
            return far
        z0 = U0v / d / sc
        b = self._b.copy()
        b[:6] = -z0
        self._solver.update(b=b)
        sol = self._solver.solve()
        status = str(sol.status)
        if status not in _SOLVED:
            raise SolverError(f"projection onto the feasible set (Clarabel) ended with status {status!r}")
        X = project_sectors(p, np.asarray(sol.x[: self._n3], dtype=float).reshape(p.n, 3), sc)
        zs = -(p.B @ X.ravel()) / d
        upper = float(np.linalg.norm(zs - z0))
        if upper <= 0.0:
            return Projection(0.0, 0.0, zs * d * sc, np.zeros(6), status)
        w, lower = self._separating(z0, zs, upper, np.asarray(sol.z[:6], dtype=float))
        if lower > upper * (1 + 1e-9) + 1e-12:  # a separation beyond a feasible point: impossible
            raise SolverError(
                f"projection onto the feasible set is inconsistent: distance in [{lower * sc:.9g}, "
                f"{upper * sc:.9g}] N (Clarabel status {status!r})"
            )
        return Projection(lower * sc, upper * sc, zs * d * sc, w, status)

    def _far(self, U0: FloatArray) -> Projection | None:
        """The bracket of a wrench far beyond the whole set, without a solve (physical units, no overflow).

        U lies in the ball of radius ``R = sum_i lambda_bar_i |D^-1 B_i|`` about 0 (0 in U, scaled
        metric), so the distance is in ``[|D^-1 U0| - R, |D^-1 U0|]``; when ``R <= 1e-9 |D^-1 U0|``
        that is the answer to 1e-9 relative, where an interior-point solve in normalised units
        would meet only its round-off (a thrust bound of 1e-300 N).
        """
        p = self.platform
        z = U0 / self._d
        nz = float(np.linalg.norm(z))
        Bn = p.B / self._d[:, None]
        R = sum(float(p.max_thrust[i]) * float(np.linalg.norm(Bn[:, 3 * i : 3 * i + 3], 2)) for i in range(p.n))
        if not R <= 1e-9 * nz:
            return None
        return Projection(nz - R, nz, np.zeros(6), z / nz, "far: no solve")

    def _separating(self, z0: FloatArray, zs: FloatArray, dist: float, y: FloatArray) -> tuple[FloatArray, float]:
        """The better of two separating hyperplanes: ``(unit normal, w.z0 - h_Z(w))`` (normalised units).

        Candidates: the direction from the feasible point to z0, and the multipliers y of the
        equality rows (Clarabel's dual, oriented towards z0), which are accurate to the solver's
        gap where the point is accurate only to its square root.
        """
        W = [(z0 - zs) / dist]
        ny = float(np.linalg.norm(y))
        if ny > 0:
            W.append(y / ny if float(y @ (z0 - zs)) > 0 else -y / ny)
        Wa = np.array(W)
        gaps = Wa @ z0 - np.asarray(support(self.platform, Wa / self._d), dtype=float) / self._sc
        k = int(np.argmax(gaps))
        return Wa[k], float(gaps[k])
