"""Fast ray shooting in the feasible set U: ``max t  s.t.  U0 + t u (+ F s) in U``, without an SOCP solver.

The ray length is bracketed by a certified lower bound (thrusts inside every
sector that produce a wrench on the ray) and a certified upper bound (a
supporting hyperplane of U, evaluated with the closed-form support function
of :mod:`smqtool.wrenchset.support`), closed to ``GAP_TOL`` relative by the
compiled smoothed-dual Newton continuation of :mod:`smqtool.wrenchset._ray_kernel`.
The cvxpy SOCP :class:`smqtool.wrenchset.reference.cvxpy_rays.RayShooter` is the
reference it is tested against.

The kernel works in **normalised units** (wrenches ``D^-1 U / sc``, ``D = diag(1, 1, 1, L, L, L)``
with L the characteristic length and sc the largest thrust bound; unit ray directions in those
units), so that every tolerance is relative to the design's own scales: a design scaled in
length, mass or gravity gives the same iterations to round-off.

The fast path never gives up alone. A warm start that does not close its bracket is retried
cold; a cold start that does not close it hands the ray to the reference SOCP
(:class:`smqtool.wrenchset.reference.clarabel_socp.ClarabelRay`), whose bracket must close to 1e-6
relative. A start U0 on the boundary with the ray pointing out of the set (t* = 0: no point
strictly on the ray for the continuation to find, and no interior for the SOCP) is decided
by the continuation's upper bound, extrapolated along the direction its normals grow in
(``hi`` below ``_GAP_FAIL``), and the allocator's verdict on U0 (feasible: the bracket is
[0, hi]). Each hand-over is counted in ``FastRayShooter.reference_calls`` (the capability
figures say which figures needed it), and a failure of the reference too raises SolverError
with its status.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation import allocate
from smqtool.errors import SolverError
from smqtool.model.platform import Platform
from smqtool.wrenchset._ray_kernel import bracket as _bracket
from smqtool.wrenchset._ray_kernel import exact_phi
from smqtool.wrenchset.reference.clarabel_socp import ClarabelRay, normalisation

FloatArray = NDArray[np.float64]

__all__ = ["GAP_TOL", "FastRayShooter", "RayBracket", "RayShooting", "ray_frame"]

#: Relative width ``(hi - lo) / max(1, |hi|)`` (normalised units) at which a bracket is closed.
GAP_TOL = 1e-9
#: Brackets still wider than this (relative) after every stage go to the next stage of the fall-back.
_GAP_FAIL = 1e-7
#: A bracket of the reference SOCP must close to this (relative).
_REF_GAP = 1e-6
#: A stage's point counts as on the ray (lower bound) when |grad|_inf <= this (normalised): the
#: 1e-9 N level of the allocators' tolerance on (10).
_LO_TOL = 1e-10
#: First smoothing parameter of a warm start (a cold start begins at 1).
_MU_WARM = 1e-3
#: Smoothing stages, mu = 1, 0.1, ..., 1e-13.
_MAX_STAGES = 14
#: A ray direction (or start) leaves range(B) when its component off it exceeds this (relative).
_RANGE_TOL = 1e-9


def ray_frame(R: FloatArray, F: FloatArray, u: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """``(w0, N, off)`` of a ray: the normals ``w = w0 + N z`` of :mod:`smqtool.wrenchset._ray_kernel`.

    w0 (6,) lies in range(B) with ``w0.u = 1`` and ``F^T w0 = 0``, orthogonal to N; N (6, r - 1 - j)
    is an orthonormal basis of the rest of range(B) (R (6, r) an orthonormal basis of it, F (6, j)
    the free directions); ``off = |u - R R^T u|`` (u's part outside range(B)). Computed once per
    ray with numpy (LAPACK), outside the compiled kernel.
    """
    ur = R.T @ u
    off = float(np.sqrt(np.sum((u - R @ ur) ** 2)))
    r = R.shape[1]
    m = 1 + F.shape[1]
    At = np.zeros((m, r))  # rows: constraints on omega
    At[0] = ur
    for j in range(F.shape[1]):
        At[1 + j] = R.T @ F[:, j]
    rhs = np.zeros(m)
    rhs[0] = 1.0
    om = np.linalg.lstsq(At, rhs, rcond=1e-12)[0]
    Vt = np.linalg.svd(At)[2]  # full: Vt (r, r), rows m.. span the complement
    return np.ascontiguousarray(R @ om), np.ascontiguousarray(R @ Vt[m:].T), off


@dataclass(frozen=True)
class RayBracket:
    """Certified bracket of a ray length t* (units of U over units of the direction).

    Attributes
    ----------
    lo, hi : float
        ``lo <= t* <= hi``; ``-inf`` for both when no ``t >= 0`` is feasible.
    normal : ndarray, shape (6,)
        The supporting-hyperplane normal w (``w.u = 1``) behind ``hi``.
    steps : int
        Newton steps used.
    """

    lo: float
    hi: float
    normal: FloatArray
    steps: int

    @property
    def value(self) -> float:
        """The reported ray length: the certified lower bound, clipped at 0."""
        return max(self.lo, 0.0) if np.isfinite(self.lo) else float("-inf")


class RayShooting(Protocol):
    """What the capability figures and margins need of a ray shooter (fast or SOCP).

    Implementations: :class:`FastRayShooter` (the hot path) and
    :class:`smqtool.wrenchset.reference.cvxpy_rays.RayShooter` (the cvxpy reference); both are built
    as ``Shooter(platform, free=None)``.
    """

    #: Rays handed to a reference solver so far (0 for a reference itself).
    reference_calls: int

    def bracket(self, U0: ArrayLike, direction: ArrayLike, start: ArrayLike | None = None) -> RayBracket:
        """Bracket of ``max t >= 0`` with ``U0 + t direction (+ F s)`` in U, and its hyperplane normal."""
        ...

    def __call__(self, U0: ArrayLike, direction: ArrayLike) -> float:
        """The ray length (the bracket's certified lower bound, at least 0; -inf when U0 is infeasible)."""
        ...


class FastRayShooter:
    """Ray shooter for one platform (static data packed once), see the module docstring.

    Parameters
    ----------
    platform : Platform
    free : ndarray, shape (6, j), optional
        Wrench directions left free (e.g. the vertical force for the horizontal-force figure).
    """

    def __init__(self, platform: Platform, free: ArrayLike | None = None) -> None:
        self.platform = platform
        self._d, self.sc = normalisation(platform)
        self._B = np.ascontiguousarray(platform.B / self._d[:, None], dtype=float)
        self._P = np.ascontiguousarray(platform.p, dtype=float)
        self._c = np.cos(platform.joint_range)
        self._sn = np.sin(platform.joint_range)
        self._lb = np.ascontiguousarray(platform.max_thrust / self.sc)
        W = np.linalg.svd(self._B)[0]
        r = int(platform.actuation.rank)
        self._R = np.ascontiguousarray(W[:, :r])
        self._full = r == 6  # range(B) is all of R^6: every start wrench is in it
        F = np.zeros((6, 0)) if free is None else np.asarray(free, dtype=float).reshape(6, -1)
        self._free = F
        self._F = np.ascontiguousarray(F / self._d[:, None])
        self._reference: ClarabelRay | None = None
        self._last_hi, self._last_w = float("inf"), np.zeros(6)
        #: Rays handed to the reference SOCP so far (module docstring).
        self.reference_calls = 0

    def bracket(self, U0: ArrayLike, direction: ArrayLike, start: ArrayLike | None = None) -> RayBracket:
        """Certified bracket of ``max t >= 0`` with ``U0 + t direction (+ F s)`` in U.

        Parameters
        ----------
        U0 : array_like, shape (6,)
            Start wrench, F_O at x_c [N, N m].
        direction : array_like, shape (6,)
            Ray direction (any scale), F_O.
        start : array_like, shape (6,), optional
            A normal w to start from (e.g. ``normal`` of a nearby ray): a warm start.

        Returns
        -------
        RayBracket

        Raises
        ------
        SolverError
            When neither the continuation (warm, then cold) nor the reference SOCP closes the bracket.
        """
        d = self._d
        U0n = np.ascontiguousarray(U0, dtype=float).reshape(6) / d / self.sc  # one layout: one specialisation
        un = np.ascontiguousarray(direction, dtype=float).reshape(6) / d
        nu = float(np.sqrt(np.sum(un * un)))
        R = self._R
        if not self._full and np.linalg.norm(U0n - R @ (R.T @ U0n)) > _RANGE_TOL * max(1.0, float(np.linalg.norm(U0n))):
            return RayBracket(float("-inf"), float("-inf"), np.zeros(6), 0)
        if nu == 0.0:
            raise ValueError("a ray direction must not be zero")
        un = np.ascontiguousarray(un / nu)
        w0, N, off = ray_frame(R, self._F, un)
        if off > 1e-9:  # u leaves range(B): no ray
            return RayBracket(0.0, 0.0, np.zeros(6), 0)
        back = self.sc / nu  # normalised ray length -> physical
        self._last_hi, self._last_w = float("inf"), np.zeros(6)
        if start is not None:  # physical normal (w.direction = 1) -> normalised (w_n.u_n = 1)
            ws = np.ascontiguousarray(np.asarray(start, dtype=float).reshape(6) * d * nu)
            got = self._kernel(w0, N, U0n, ws, _MU_WARM)
            if got is not None:
                return self._physical(*got, nu, back)
        got = self._kernel(w0, N, U0n, np.zeros(6), 1.0)
        if got is not None:
            return self._physical(*got, nu, back)
        hi, w = self._extrapolate(w0, U0n)
        if hi <= _GAP_FAIL and allocate(self.platform, U0).feasible:
            # U0 on the boundary with the ray pointing out: t* in [0, hi], hi ~ 0 (no point strictly
            # on the ray exists for the continuation to find, and the SOCP has no interior)
            return RayBracket(0.0, hi * back, w / self._d / nu, 0)
        return self._by_reference(U0, direction)

    def _extrapolate(self, w0: FloatArray, U0n: FloatArray) -> tuple[float, FloatArray]:
        """Best upper bound along ``w0 + K (w_last - w0)``, K = 1, 10, ..., 1e12 (normalised units).

        Where the supporting hyperplane at U0 contains the ray (t* = 0 on a pointed or curved
        boundary) the optimal normal is at infinity: the continuation's normals grow along one
        direction, and following it drives the exact bound ``Phi`` to 0 like 1/K.
        """
        best, wb = self._last_hi, self._last_w
        if not np.isfinite(best):  # no continuation ran (or it proved nothing): no direction to follow
            return best, wb
        step = self._last_w - w0  # in the normals' plane w.u = 1: every w0 + K step keeps w.u = 1
        for K in 10.0 ** np.arange(1, 13):
            w = np.ascontiguousarray(w0 + K * step)
            h = float(exact_phi(w, self._B, self._P, self._c, self._sn, self._lb, U0n))
            if h < best:
                best, wb = h, w
        return best, wb

    def _kernel(
        self, w0: FloatArray, N: FloatArray, U0n: FloatArray, ws: FloatArray, mu0: float
    ) -> tuple[float, float, FloatArray, int] | None:
        """One continuation (normalised units): ``(lo, hi, w, steps)``, or None when it did not close.

        The upper bound and normal of the last run are kept in ``_last_hi`` and ``_last_w``.
        """
        w = np.zeros(6)
        lo, hi, steps = _bracket(
            w0, N, self._B, self._P, self._c, self._sn, self._lb, U0n, ws,
            GAP_TOL, _LO_TOL, _MAX_STAGES, mu0, w,
        )  # fmt: skip
        self._last_hi, self._last_w = hi, w
        if hi == float("-inf") or hi - lo <= _GAP_FAIL * max(1.0, abs(hi)):
            return lo, hi, w, steps
        return None

    def _physical(self, lo: float, hi: float, w: FloatArray, steps: int, nu: float, back: float) -> RayBracket:
        """A normalised bracket in physical units (normal with ``w.direction = 1``)."""
        if hi == float("-inf"):
            return RayBracket(hi, hi, w / self._d / nu, steps)
        return RayBracket(lo * back, hi * back, w / self._d / nu, steps)

    def _by_reference(self, U0: ArrayLike, direction: ArrayLike) -> RayBracket:
        """The reference SOCP's bracket (module docstring); SolverError when it does not close."""
        if self._reference is None:
            self._reference = ClarabelRay(self.platform, self._free)
        self.reference_calls += 1
        lo, hi, w, status = self._reference.bracket(U0, direction)
        k = float(np.linalg.norm(np.asarray(direction, dtype=float).reshape(6) / self._d)) / self.sc
        if lo == float("-inf") or (hi - lo) * k <= _REF_GAP * max(1.0, abs(hi) * k):  # normalised units
            return RayBracket(lo, hi, w, 0)
        raise SolverError(
            f"ray shooting did not close its bracket for {self.platform.name}, nor did the reference "
            f"SOCP (Clarabel {status}: [{lo:.9g}, {hi:.9g}], direction "
            f"{np.round(np.asarray(direction, dtype=float), 4).tolist()})"
        )

    def __call__(self, U0: ArrayLike, direction: ArrayLike) -> float:
        """Largest t >= 0 with ``U0 + t direction`` feasible (the certified lower bound); -inf if none."""
        return self.bracket(U0, direction).value
