"""Time-optimal path parameterisation under the exact SmQ constraints (TOPP-RA-style reachability).

Along a fixed geometric path the required wrench is
``U = a(s) s_ddot + b(s) s_dot^2 + c(s)`` (:mod:`smqtool.trajectory.path_dynamics`).
With ``x = s_dot^2`` and ``u = s_ddot`` it is affine in (u, x), and

    U in 𝒰  <=>  there exist Lambda_i in K_i with  -B Lambda = a u + b x + c

is a second-order-cone condition on (u, x, Lambda) (Proposition 2, cones (2)
and bounds (12)). So the time-optimal profile can be found *exactly* (no
polytope of 𝒰) by reachability analysis in the manner of TOPP-RA (Pham &
Pham, "A new approach to time-optimal path parameterization based on
reachability analysis", IEEE T-RO 2018):

* grid 0 = s_0 < ... < s_N = 1 (uniform, plus the path's stops and curvature jumps), Delta_i = s_{i+1} - s_i; x_i at the
  grid points, u_i constant on [s_i, s_{i+1}], so x_{i+1} = x_i + 2 Delta_i u_i;
* stage i is *admissible* when (u_i, x_i) satisfies the constraints at s_i
  (collocation), optionally with limits on the tracked point's speed
  |p'(s)| s_dot <= v_max and acceleration |p' s_ddot + p'' s_dot^2| <= a_max;
* backward pass: controllable sets K_N = {x_end} (and {0} at the path's stops),
  K_i = {x : exists u, (u, x) admissible at i, x + 2 Delta_i u in K_{i+1}}, each an
  interval [lo_i, hi_i] found by two SOCPs (min and max x);
* forward pass: x_0 = x_start in K_0, then greedily the largest u_i with
  x_i + 2 Delta_i u_i in K_{i+1}; this gives the largest x at every grid point,
  i.e. the time-optimal profile of the discretised problem;
* duration T = sum_i 2 Delta_i / (sqrt(x_i) + sqrt(x_{i+1})) (constant s_ddot per interval).

The SOCPs are cvxpy problems built ONCE with parameters (DPP) and re-solved
per stage with Clarabel: one for the controllable sets (and the maximum
velocity curve), one for the forward steps.

Safety margin: with ``safety = S`` the sets are shrunk to
``|Lambda_i| <= (1 - S) lambda_bar_i`` and tilt ``<= (1 - S) phi_i``, so the
retimed task keeps a margin where the collocation grid does not look
(between grid points), and the certificate at a finer sampling has slack.

Numerical safeguards: x is capped at X_CAP and |u| at U_CAP (where the path
does not move, a = b = 0, nothing else bounds them); the controllable sets
are shrunk by a relative 1e-7 so that round-off does not push the forward pass
out of them.

Differences to the paper: Section III-B slows the whole task uniformly; this
is the "dynamics-based planning" the paper leaves to future work. Differences
to TOPP-RA: its constraints are polytopes in the wrench (or cones in (u, x)
alone); here the thrust vectors Lambda_i are extra variables of each stage,
which represents 𝒰 exactly.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from smqtool.errors import InfeasibleError, SmqError, SolverError
from smqtool.model.platform import Platform
from smqtool.trajectory.path_dynamics import GeometricPath, PathDynamics, path_dynamics

FloatArray = NDArray[np.float64]

__all__ = ["ToppLimits", "ToppResult", "X_CAP", "U_CAP", "time_optimal", "StageSolver"]

#: Cap on x = s_dot^2 [1/s^2] (s in [0, 1]: the whole path in 10 ms) and on |s_ddot| [1/s^2].
X_CAP = 1.0e4
U_CAP = 1.0e6
_SHRINK = 1e-7
_OK = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
_INFEASIBLE = (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE)
_CLARABEL = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9}


@dataclass(frozen=True)
class ToppLimits:
    """Extra limits on the retiming.

    Attributes
    ----------
    safety : float
        S in [0, 1): the sets are shrunk to (1 - S) lambda_bar_i and (1 - S) phi_i.
    max_speed : float or None
        Tracked point speed limit |x_dot| [m/s], F_W.
    max_accel : float or None
        Tracked point acceleration limit |x_ddot| [m/s^2], F_W (kinematic; gravity not included).
    sdot_start, sdot_end : float
        Boundary path speeds s_dot [1/s] (0, 0: rest to rest).
    """

    safety: float = 0.0
    max_speed: float | None = None
    max_accel: float | None = None
    sdot_start: float = 0.0
    sdot_end: float = 0.0

    def validate(self) -> None:
        """Raise SmqError for impossible values."""
        if not (0.0 <= self.safety < 1.0):
            raise SmqError(f"safety must be in [0, 1), got {self.safety}")
        for name, v in (("max_speed", self.max_speed), ("max_accel", self.max_accel)):
            if v is not None and not (v > 0 and math.isfinite(v)):
                raise SmqError(f"{name} must be a finite number > 0, got {v}")
        for name, v in (("sdot_start", self.sdot_start), ("sdot_end", self.sdot_end)):
            if not (v >= 0 and v * v <= X_CAP):
                raise SmqError(f"{name} must be in [0, {math.sqrt(X_CAP):g}], got {v}")


@dataclass(frozen=True)
class ToppResult:
    """Time-optimal speed profile along a path.

    Attributes
    ----------
    s : ndarray, shape (N+1,)
        Grid, s in [0, 1].
    sdot : ndarray, shape (N+1,)
        s_dot at the grid points [1/s].
    sddot : ndarray, shape (N,)
        s_ddot on each interval [1/s^2] (constant per interval).
    t : ndarray, shape (N+1,)
        Time at the grid points [s], t[0] = 0.
    duration : float
        t[-1] [s].
    controllable : ndarray, shape (N+1, 2)
        [lo_i, hi_i] of the controllable sets, in x = s_dot^2 [1/s^2].
    mvc : ndarray, shape (N+1,)
        Maximum velocity curve sqrt(max admissible x) at each grid point [1/s]
        (capped at sqrt(X_CAP); ``nan`` when not computed).
    status : tuple of str
        Per-stage solver status of the forward pass (``optimal`` or
        ``optimal_inaccurate``; the last stage is ``end``).
    limits : ToppLimits
    dynamics : PathDynamics
        a, b, c at the grid points.
    solves : int
        Number of SOCPs solved.
    """

    s: FloatArray
    sdot: FloatArray
    sddot: FloatArray
    t: FloatArray
    duration: float
    controllable: FloatArray
    mvc: FloatArray
    status: tuple[str, ...]
    limits: ToppLimits
    dynamics: PathDynamics
    solves: int

    def at_times(self, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """s(t), s_dot(t), s_ddot(t) at times (m,) [s] in [0, duration] (constant s_ddot per interval)."""
        tt = np.clip(np.asarray(times, dtype=float), 0.0, self.duration)
        k = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, self.s.size - 2)
        tau = tt - self.t[k]
        u = self.sddot[k]
        s = self.s[k] + self.sdot[k] * tau + 0.5 * u * tau**2
        sd = self.sdot[k] + u * tau
        return np.clip(s, 0.0, 1.0), np.maximum(sd, 0.0), u


class StageSolver:
    """The per-stage SOCPs with Lambda as auxiliary variables, built once (DPP) and re-solved.

    Stage i constrains (u, x) at both ends of its interval (first-order
    interpolation scheme of TOPP-RA): at s_i with (u, x) and at s_{i+1} with
    (u, x + 2 Delta_i u), each with its own thrust vectors. The region in
    (u, x) is convex, so where a, b, c vary little over an interval the
    constraints hold in between too (pure collocation, s_i only, lets x grow
    unchecked inside the interval). Without a successor (the last grid point,
    the maximum velocity curve) both ends are the same point.

    Parameters
    ----------
    platform : Platform
    limits : ToppLimits
    """

    def __init__(self, platform: Platform, limits: ToppLimits) -> None:
        n = platform.n
        S = limits.safety
        self.limits = limits
        lam_bar = platform.max_thrust * (1.0 - S)
        phi = platform.joint_range * (1.0 - S)
        self.solves = 0
        B = platform.B

        def admissible(au: cp.Expression, rest: cp.Expression) -> list[cp.Constraint]:
            """-B Lambda = au + rest with Lambda_i in the (shrunk) sectors K_i."""
            lam = cp.Variable(3 * n)
            out: list[cp.Constraint] = [B @ lam == -(au + rest)]
            for i in range(n):
                li = lam[3 * i : 3 * i + 3]
                out.append(cp.SOC(cp.Constant(float(lam_bar[i])), li))
                out.append(cp.SOC((platform.p[i] / math.cos(float(phi[i]))) @ li, li))
            return out

        def par(k: int | None = None, nonneg: bool = False) -> cp.Parameter:
            return cp.Parameter(k, nonneg=nonneg) if k else cp.Parameter(nonneg=nonneg)

        # Per end e in (0: s_i, 1: s_{i+1}): U_e = A_e u + Bx_e x + C_e, speed^2 = Vu_e u + Vx_e x,
        # tracked-point acceleration = Pu_e u + Px_e x.
        self.A, self.Bx, self.C = [par(6) for _ in range(2)], [par(6) for _ in range(2)], [par(6) for _ in range(2)]
        self.Vu, self.Vx = [par() for _ in range(2)], [par() for _ in range(2)]
        self.Pu, self.Px = [par(3) for _ in range(2)], [par(3) for _ in range(2)]
        self.d2 = par(nonneg=True)
        self.lo, self.hi, self.w = par(), par(), par()
        u, x = cp.Variable(), cp.Variable()
        cons: list[cp.Constraint] = [x >= 0, x <= X_CAP, cp.abs(u) <= U_CAP]
        cons += [x + self.d2 * u >= self.lo, x + self.d2 * u <= self.hi]
        for e in range(2):
            cons += admissible(self.A[e] * u, self.Bx[e] * x + self.C[e])
            if limits.max_speed is not None:
                cons.append(self.Vu[e] * u + self.Vx[e] * x <= limits.max_speed**2)
            if limits.max_accel is not None:
                cons.append(cp.norm(self.Pu[e] * u + self.Px[e] * x) <= limits.max_accel)
        self._u1, self._x1 = u, x
        self._p1 = cp.Problem(cp.Minimize(self.w * x), cons)
        # Forward step: x fixed, so x-terms are parameters (DPP forbids parameter products).
        self.fA, self.fC = [par(6) for _ in range(2)], [par(6) for _ in range(2)]
        self.fVu, self.fVr = [par() for _ in range(2)], [par() for _ in range(2)]
        self.fPu, self.fPc = [par(3) for _ in range(2)], [par(3) for _ in range(2)]
        self.fd2, self.flo, self.fhi = par(nonneg=True), par(), par()
        u2 = cp.Variable()
        cons2: list[cp.Constraint] = [cp.abs(u2) <= U_CAP, self.fd2 * u2 >= self.flo, self.fd2 * u2 <= self.fhi]
        for e in range(2):
            cons2 += admissible(self.fA[e] * u2, self.fC[e])
            if limits.max_speed is not None:
                cons2.append(self.fVu[e] * u2 <= self.fVr[e])
            if limits.max_accel is not None:
                cons2.append(cp.norm(self.fPu[e] * u2 + self.fPc[e]) <= limits.max_accel)
        self._u2 = u2
        self._p2 = cp.Problem(cp.Maximize(u2), cons2)

    def _solve(self, prob: cp.Problem) -> str:
        self.solves += 1
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # "solution may be inaccurate": status kept per stage
                prob.solve(solver=cp.CLARABEL, **_CLARABEL)
        except cp.error.SolverError:
            return "solver_error"
        return str(prob.status)

    @staticmethod
    def _ends(D: PathDynamics, Dn: PathDynamics, i: int, d2: float) -> list[tuple[FloatArray, ...]]:
        """Per end: (A, Bx, C, Vu, Vx, Pu, Px) of U = A u + Bx x + C etc., for u and x at s_i.

        ``Dn`` holds the coefficients at the grid points seen from the left (the
        end of an interval; differs from ``D`` at waypoint corners).
        """
        j = min(i + 1, D.s.size - 1) if d2 > 0 else i
        out: list[tuple[FloatArray, ...]] = []
        for E, k, shift in ((D, i, 0.0), (Dn if d2 > 0 else D, j, d2)):
            P = E.points
            v2 = float(P.d1[k] @ P.d1[k])
            out.append(
                (
                    E.a[k] + E.b[k] * shift,
                    E.b[k],
                    E.c[k],
                    np.array(v2 * shift),
                    np.array(v2),
                    P.d1[k] + P.d2[k] * shift,
                    P.d2[k],
                )
            )
        return out

    def x_range(
        self, D: PathDynamics, Dn: PathDynamics, i: int, d2: float, lo: float, hi: float
    ) -> tuple[float, float] | None:
        """[min x, max x] admissible on interval i with x + d2 u in [lo, hi]; None when empty.

        Raises
        ------
        SolverError
            Any status other than optimal / infeasible.
        """
        for e, (A, Bx, C, Vu, Vx, Pu, Px) in enumerate(self._ends(D, Dn, i, d2)):
            self.A[e].value, self.Bx[e].value, self.C[e].value = A, Bx, C
            self.Vu[e].value, self.Vx[e].value = float(Vu), float(Vx)
            self.Pu[e].value, self.Px[e].value = Pu, Px
        self.d2.value, self.lo.value, self.hi.value = d2, lo, hi
        out = []
        for w in (1.0, -1.0):
            self.w.value = w
            st = self._solve(self._p1)
            if st in _INFEASIBLE:
                return None
            if st not in _OK or self._x1.value is None:
                raise SolverError(f"stage {i} (s = {D.s[i]:.6g}): controllable-set SOCP returned {st}")
            out.append(float(self._x1.value))
        return max(out[0], 0.0), max(out[1], 0.0)

    def max_u(
        self, D: PathDynamics, Dn: PathDynamics, i: int, x: float, d2: float, lo: float, hi: float
    ) -> tuple[float, str] | None:
        """Largest u admissible on interval i with x fixed and x + d2 u in [lo, hi]; None when none."""
        for e, (A, Bx, C, Vu, Vx, Pu, Px) in enumerate(self._ends(D, Dn, i, d2)):
            self.fA[e].value, self.fC[e].value = A, Bx * x + C
            vmax2 = self.limits.max_speed**2 if self.limits.max_speed is not None else 0.0
            self.fVu[e].value, self.fVr[e].value = float(Vu), vmax2 - float(Vx) * x
            self.fPu[e].value, self.fPc[e].value = Pu, Px * x
        self.fd2.value, self.flo.value, self.fhi.value = d2, lo - x, hi - x
        st = self._solve(self._p2)
        if st in _INFEASIBLE:
            return None
        if st not in _OK or self._u2.value is None:
            raise SolverError(f"stage {i} (s = {D.s[i]:.6g}): forward-step SOCP returned {st}")
        return float(self._u2.value), st


def _grid(n: int, breaks: FloatArray) -> FloatArray:
    """Uniform grid of n intervals on [0, 1] with the stops and knots as grid points.

    A uniform point closer than a quarter interval to a stop/knot is replaced
    by it, so the grid has n + 1 points plus at most one per stop/knot.
    """
    s = np.linspace(0.0, 1.0, n + 1)
    if breaks.size:
        near = np.min(np.abs(s[:, None] - breaks[None, :]), axis=1) < 0.25 / n
        s = np.union1d(s[~near], breaks)
    return np.asarray(s, dtype=float)


def _where(D: PathDynamics, i: int) -> str:
    N = D.s.size - 1
    what = "the start of the path" if i == 0 else "the end of the path" if i == N else "grid point"
    return f"{what} (s = {D.s[i]:.4g}, stage {i} of {N})"


def time_optimal(
    platform: Platform,
    path: GeometricPath,
    grid: int | FloatArray = 200,
    limits: ToppLimits | None = None,
    mvc: bool = True,
) -> ToppResult:
    """Time-optimal speed profile of ``path`` under the exact constraints (module docstring).

    Parameters
    ----------
    platform : Platform
    path : GeometricPath
    grid : int or array_like
        Number of uniform intervals N >= 2, or an explicit grid (strictly
        increasing from 0 to 1, containing ``path.breaks``; used as given,
        e.g. to share a grid with another solver). With an int: N (N + 1 grid points; the stops
        ``path.breaks`` and curvature jumps ``path.knots`` are added as grid
        points, see :func:`_grid`).
    limits : ToppLimits, optional
        Safety margin, speed/acceleration limits, boundary speeds (default rest to rest, no margin).
    mvc : bool
        Also compute the maximum velocity curve (N + 1 more SOCPs; for the plot).

    Returns
    -------
    ToppResult

    Raises
    ------
    SmqError
        grid < 2, or impossible limits.
    InfeasibleError
        No retiming exists: the boundary speed is not admissible at the start or
        end (e.g. infeasible even at rest), or a controllable set is empty.
    SolverError
        A stage SOCP fails.
    """
    lim = limits or ToppLimits()
    lim.validate()
    if isinstance(grid, int | np.integer):
        if grid < 2:
            raise SmqError(f"grid must have at least 2 intervals, got {grid}")
        s = _grid(int(grid), np.union1d(path.breaks, path.knots))
    else:
        s = np.asarray(grid, dtype=float)
        if s.ndim != 1 or s.size < 3 or s[0] != 0.0 or s[-1] != 1.0 or np.any(np.diff(s) <= 0):
            raise SmqError("an explicit grid must be strictly increasing from 0 to 1 with at least 3 points")
        if not np.all(np.isin(path.breaks, s)):
            raise SmqError("an explicit grid must contain the path's stops (path.breaks)")
    N = s.size - 1
    stops = np.isin(s, path.breaks)
    D = path_dynamics(platform, path, s)
    Dn = path_dynamics(platform, path, s, side="left")
    solver = StageSolver(platform, lim)
    delta = np.diff(s)
    xs, xe = lim.sdot_start**2, lim.sdot_end**2
    K = np.zeros((N + 1, 2))
    # Rest at an end means staying there: the static wrench c = G - F_e must be feasible (u = 0, x = 0).
    for i, sd0 in ((0, lim.sdot_start), (N, lim.sdot_end)):
        if sd0 == 0 and solver.max_u(D.at(i), D.at(i), 0, 0.0, 1.0, 0.0, 0.0) is None:
            raise InfeasibleError(
                f"no retiming exists: {_where(D, i)} cannot be held at rest "
                "(its static wrench G(R) - F_e is outside the feasible set, even with the safety margin)"
            )
    # The end stage: x_end admissible with some u (no successor constraint: d2 = 0).
    end = solver.x_range(D, Dn, N, 0.0, xe, xe)
    if end is None:
        raise InfeasibleError(
            f"no retiming exists: {_where(D, N)} is not feasible at s_dot = {lim.sdot_end:g}"
            + (" (infeasible even at rest)" if xe == 0 else "")
        )
    K[N] = (xe, xe)
    for i in range(N - 1, -1, -1):
        r = solver.x_range(D, Dn, i, 2 * delta[i], K[i + 1, 0], K[i + 1, 1])
        if r is None:
            raise InfeasibleError(
                f"no retiming exists: from {_where(D, i)} the rest of the path cannot be flown "
                "within the feasible set (empty controllable set)"
            )
        lo, hi = r
        if stops[i]:
            if lo > 1e-9:
                raise InfeasibleError(f"no retiming exists: the path cannot stop at {_where(D, i)} (a waypoint)")
            K[i] = (0.0, 0.0)
            continue
        K[i] = (lo * (1 + _SHRINK), max(hi * (1 - _SHRINK), lo * (1 + _SHRINK))) if hi > lo else (lo, hi)
    if not (K[0, 0] - 1e-9 * (1 + xs) <= xs <= K[0, 1] + 1e-9 * (1 + xs)):
        first = solver.x_range(D, Dn, 0, 0.0, xs, xs)
        why = "is not feasible at" if first is None else "cannot be left at"
        raise InfeasibleError(
            f"no retiming exists: {_where(D, 0)} {why} s_dot = {lim.sdot_start:g}"
            + (" (infeasible even at rest)" if xs == 0 and first is None else "")
        )
    x = np.zeros(N + 1)
    u = np.zeros(N)
    status: list[str] = []
    x[0] = xs
    for i in range(N):
        r2 = solver.max_u(D, Dn, i, x[i], 2 * delta[i], K[i + 1, 0], K[i + 1, 1])
        if r2 is None:
            raise SolverError(f"forward pass left the controllable sets at {_where(D, i)} (x = {x[i]:.6g})")
        x[i + 1] = float(np.clip(x[i] + 2 * delta[i] * r2[0], K[i + 1, 0], K[i + 1, 1]))
        u[i] = (x[i + 1] - x[i]) / (2 * delta[i])
        status.append(r2[1])
    x[N] = xe
    u[N - 1] = (x[N] - x[N - 1]) / (2 * delta[N - 1])
    status.append("end")
    sd = np.sqrt(np.maximum(x, 0.0))
    den = sd[:-1] + sd[1:]
    if np.any(den <= 0):
        k = int(np.flatnonzero(den <= 0)[0])
        raise InfeasibleError(f"no retiming exists: the profile stops between s = {s[k]:.4g} and {s[k + 1]:.4g}")
    dt = 2 * delta / den
    t = np.concatenate([[0.0], np.cumsum(dt)])
    curve = np.full(N + 1, np.nan)
    if mvc:
        for i in range(N + 1):
            r = solver.x_range(D, Dn, i, 0.0, 0.0, X_CAP)
            curve[i] = math.sqrt(r[1]) if r is not None else 0.0
    return ToppResult(s, sd, u, t, float(t[-1]), K, curve, tuple(status), lim, D, solver.solves)
