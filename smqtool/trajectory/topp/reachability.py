"""Time-optimal path parameterisation under the exact SmQ constraints (TOPP-RA-style reachability).

Along a fixed geometric path the required wrench is
``U = a(s) s_ddot + b(s) s_dot^2 + c(s)`` (:mod:`smqtool.trajectory.topp.path_dynamics`).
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
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import ArgumentError, BudgetError, InfeasibleError, SolverError
from smqtool.limits import MAX_GRID
from smqtool.model.platform import Platform
from smqtool.trajectory.status import StageStatus
from smqtool.trajectory.topp.path_dynamics import GeometricPath, PathDynamics, path_dynamics
from smqtool.trajectory.topp.stage import U_CAP, X_CAP, Stage, StageSolver, ToppLimits

FloatArray = NDArray[np.float64]

__all__ = [
    "MAX_GRID", "ToppLimits", "ToppResult", "X_CAP", "U_CAP", "grid_points", "profile_with", "time_optimal",
    "StageSolver",
]  # fmt: skip

#: Relative shrink of the controllable sets, so that round-off does not push the forward pass out of them.
_SHRINK = 1e-7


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
    status : tuple of StageStatus
        Per-stage solver status of the forward pass (``optimal`` or
        ``optimal_inaccurate``; the last stage is ``end``).
    limits : ToppLimits
    dynamics : PathDynamics
        a, b, c at the grid points.
    solves : int
        Number of SOCPs solved.
    reason : str
        One sentence for people (duration, grid, inaccurate stages).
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
    reason: str = ""

    def at_times(self, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """s(t), s_dot(t), s_ddot(t) at times (m,) [s] in [0, duration] (constant s_ddot per interval)."""
        tt = np.clip(np.asarray(times, dtype=float), 0.0, self.duration)
        k = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, self.s.size - 2)
        tau = tt - self.t[k]
        u = self.sddot[k]
        s = self.s[k] + self.sdot[k] * tau + 0.5 * u * tau**2
        sd = self.sdot[k] + u * tau
        return np.clip(s, 0.0, 1.0), np.maximum(sd, 0.0), u


def _grid(n: int, breaks: FloatArray) -> FloatArray:
    """Uniform grid of n intervals on [0, 1] with the stops and knots as grid points.

    A uniform point closer than a quarter interval to a stop/knot is replaced
    by it (the ends 0 and 1 are never replaced), so the grid has n + 1 points plus
    at most one per stop/knot.
    """
    s = np.linspace(0.0, 1.0, n + 1)
    if breaks.size:
        near = np.min(np.abs(s[:, None] - breaks[None, :]), axis=1) < 0.25 / n
        near[[0, -1]] = False  # the ends 0 and 1 always stay (a coarse grid used to lose them)
        s = np.union1d(s[~near], breaks)
    return np.asarray(s, dtype=float)


def _where(D: PathDynamics, i: int) -> str:
    N = D.s.size - 1
    what = "the start of the path" if i == 0 else "the end of the path" if i == N else "grid point"
    return f"{what} (s = {D.s[i]:.4g}, stage {i} of {N})"


def _grid_of(path: GeometricPath, grid: int | FloatArray) -> FloatArray:
    """The grid points s: ``grid`` uniform intervals plus the path's stops and knots, or the explicit grid."""
    if isinstance(grid, int | np.integer):
        if grid < 2:
            raise ArgumentError("grid", f"must have at least 2 intervals, got {grid}")
        if grid > MAX_GRID:
            raise BudgetError("grid", f"{grid} intervals exceed the limit of {MAX_GRID:,}: use a coarser grid")
        return _grid(int(grid), np.union1d(path.breaks, path.knots))
    s = np.asarray(grid, dtype=float)
    if s.ndim != 1 or s.size < 3 or s[0] != 0.0 or s[-1] != 1.0 or np.any(np.diff(s) <= 0):
        raise ArgumentError("grid", "an explicit grid must be strictly increasing from 0 to 1 with at least 3 points")
    if not np.all(np.isin(path.breaks, s)):
        raise ArgumentError("grid", "an explicit grid must contain the path's stops (path.breaks)")
    return s


def grid_points(path: GeometricPath, grid: int | FloatArray) -> FloatArray:
    """The grid of :func:`time_optimal` for ``grid`` (an interval count, or an explicit grid).

    Raises
    ------
    ArgumentError, BudgetError
        As :func:`time_optimal`.
    """
    return _grid_of(path, grid)


def _controllable(
    solver: Stage, D: PathDynamics, Dn: PathDynamics, stops: NDArray[np.bool_], lim: ToppLimits
) -> FloatArray:
    """Backward pass: the controllable sets [lo_i, hi_i] in x = s_dot^2, shape (N+1, 2)."""
    s = D.s
    N = s.size - 1
    delta = np.diff(s)
    xs, xe = lim.sdot_start**2, lim.sdot_end**2
    K = np.zeros((N + 1, 2))
    # Rest at an end means staying there: the static wrench c = G - F_e must be feasible (u = 0, x = 0).
    for i, sd0 in ((0, lim.sdot_start), (N, lim.sdot_end)):
        if sd0 == 0 and not solver.holds_at_rest(D, i):
            raise InfeasibleError(
                f"no retiming exists: {_where(D, i)} cannot be held at rest "
                "(its static wrench G(R) - F_e is outside the feasible set, even with the safety margin)"
            )
    # The end stage: x_end admissible with some u (no successor constraint: d2 = 0).
    if solver.x_range(D, Dn, N, 0.0, xe, xe) is None:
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
    return K


def _forward(
    solver: Stage, D: PathDynamics, Dn: PathDynamics, K: FloatArray, lim: ToppLimits
) -> tuple[FloatArray, FloatArray, list[StageStatus]]:
    """Forward pass: x = s_dot^2 at the grid points (N+1,), u = s_ddot per interval (N,), stage statuses."""
    N = D.s.size - 1
    delta = np.diff(D.s)
    x = np.zeros(N + 1)
    u = np.zeros(N)
    status: list[StageStatus] = []
    x[0] = lim.sdot_start**2
    for i in range(N):
        r2 = solver.max_u(D, Dn, i, x[i], 2 * delta[i], K[i + 1, 0], K[i + 1, 1])
        if r2 is None:
            raise SolverError(f"forward pass left the controllable sets at {_where(D, i)} (x = {x[i]:.6g})")
        x[i + 1] = float(np.clip(x[i] + 2 * delta[i] * r2[0], K[i + 1, 0], K[i + 1, 1]))
        u[i] = (x[i + 1] - x[i]) / (2 * delta[i])
        status.append(r2[1])
    x[N] = lim.sdot_end**2
    u[N - 1] = (x[N] - x[N - 1]) / (2 * delta[N - 1])
    status.append(StageStatus.END)
    return x, u, status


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
    ArgumentError
        grid < 2, or impossible limits.
    InfeasibleError
        No retiming exists: the boundary speed is not admissible at the start or
        end (e.g. infeasible even at rest), or a controllable set is empty.
    SolverError
        A stage SOCP fails.
    """
    lim = limits or ToppLimits()
    lim.validate()
    s = _grid_of(path, grid)
    D = path_dynamics(platform, path, s)
    Dn = path_dynamics(platform, path, s, side="left")
    return profile_with(StageSolver(platform, lim), path, D, Dn, lim, mvc)


def profile_with(
    solver: Stage, path: GeometricPath, D: PathDynamics, Dn: PathDynamics, lim: ToppLimits, mvc: bool = True
) -> ToppResult:
    """The time-optimal profile on the grid ``D.s`` with a given stage solver (see :func:`time_optimal`).

    ``D`` and ``Dn`` are the path dynamics at the grid points seen from the right and from the left;
    ``D`` is the result's ``dynamics``. The solver decides what is admissible (the nominal design's
    :class:`StageSolver`, or every vertex of an uncertainty set).
    """
    s = D.s
    N = s.size - 1
    K = _controllable(solver, D, Dn, np.isin(s, path.breaks), lim)
    x, u, status = _forward(solver, D, Dn, K, lim)
    sd = np.sqrt(np.maximum(x, 0.0))
    den = sd[:-1] + sd[1:]
    if np.any(den <= 0):
        k = int(np.flatnonzero(den <= 0)[0])
        raise InfeasibleError(f"no retiming exists: the profile stops between s = {s[k]:.4g} and {s[k + 1]:.4g}")
    t = np.concatenate([[0.0], np.cumsum(2 * np.diff(s) / den)])
    curve = np.full(N + 1, np.nan)
    if mvc:
        for i in range(N + 1):
            r = solver.x_range(D, Dn, i, 0.0, 0.0, X_CAP)
            curve[i] = math.sqrt(r[1]) if r is not None else 0.0
    inacc = sum(1 for st in status if st is StageStatus.OPTIMAL_INACCURATE)
    reason = f"{float(t[-1]):.6g} s on a {N}-interval grid; {inacc} of {N} stages solved at reduced accuracy"
    return ToppResult(s, sd, u, t, float(t[-1]), K, curve, tuple(status), lim, D, solver.solves, reason)
