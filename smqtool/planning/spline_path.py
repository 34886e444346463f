"""The path through the waypoints: a uniform cubic B-spline, shaped by a point-mass minimum-time SOCP.

Unknowns: the control points P_0 .. P_{n-1} (F_W [m]) of a uniform cubic B-spline
in time with knot spacing h [s] (:mod:`smqtool.trajectory.tasks.bspline`); leg k
(waypoint k to k+1) gets m_k segments, so waypoint k is reached at knot
J_k = m_0 + ... + m_{k-1}, where the curve is (P_J + 4 P_{J+1} + P_{J+2}) / 6.
Constraints, all convex (second-order cones and half-spaces) for a fixed h:

* rest at the ends: P_0 = P_2 and (P_0 + 2 P_1) / 3 = first point (velocity 0 there), the same at the end;
* every interior waypoint within its tolerance: |(P_J + 4 P_{J+1} + P_{J+2}) / 6 - W_k| <= (1 - TOL_MARGIN) delta_k;
  a stop: equality and P_J = P_{J+2} (at rest there);
* acceleration: the acceleration of a cubic B-spline is the piecewise-linear curve
  through (P_i - 2 P_{i+1} + P_{i+2}) / h^2, so |P_i - 2 P_{i+1} + P_{i+2}| <= a_max h^2
  bounds |x_ddot(t)| <= a_max everywhere (exactly, not only at the knots);
* speed (optional): |P_{i+1} - P_i| <= v_max h bounds |x_dot(t)| <= v_max everywhere;
* corridor: the 4 control points of each segment lie in the box assigned to it, so by the
  convex-hull property the whole segment does (exact containment).

The duration h (m_0 + ... ) is minimised by bisection on h (the problem is
quasi-convex: feasible for every h above the minimum); at the final h the
squared third differences (jerk) are minimised. This point-mass problem, with
a_max the design's guaranteed acceleration at the route's attitude, only shapes the
path: the timing is then computed exactly along it (time-optimal retiming).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from smqtool.errors import InfeasibleError, SolverError
from smqtool.planning.route import RouteSpec

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["TOL_MARGIN", "SplinePath", "PathProblem", "assign_boxes", "shortest_time_path"]

#: Share of each tolerance kept in reserve by the path (the dense check must see the pass within it).
TOL_MARGIN = 0.03
#: Relative width at which the bisection on h stops.
_H_RTOL = 0.01


@dataclass(frozen=True)
class SplinePath:
    """A planned B-spline path.

    Attributes
    ----------
    control : ndarray, shape (n, 3)
        Control points, F_W [m].
    segments : ndarray, shape (k-1,)
        Segments per leg m_k.
    h : float
        Knot spacing of the point-mass plan [s].
    solves : int
        SOCPs solved.
    """

    control: FloatArray
    segments: IntArray
    h: float
    solves: int

    @property
    def point_mass_duration(self) -> float:
        """h times the number of segments [s] (the point-mass plan's duration)."""
        return float(self.h * self.segments.sum())

    @property
    def knots_at_points(self) -> FloatArray:
        """Curve parameter u in [0, 1] of each waypoint, shape (k,)."""
        J = np.concatenate([[0], np.cumsum(self.segments)])
        return np.asarray(J / J[-1], dtype=float)


def assign_boxes(route: RouteSpec, segments: IntArray) -> IntArray:
    """A corridor box per B-spline segment, shape (sum m_k,) (empty without a corridor).

    Segment i of leg k covers the fraction [i/m_k, (i+1)/m_k] of the straight leg;
    it gets the first box holding both ends of that stretch, else one holding its
    middle, else the nearest box to its middle.
    """
    if not route.corridor:
        return np.zeros(0, dtype=np.int64)
    W = route.positions
    out: list[int] = []
    for k, m in enumerate(segments):
        for i in range(int(m)):
            a, b = W[k] + (W[k + 1] - W[k]) * i / m, W[k] + (W[k + 1] - W[k]) * (i + 1) / m
            mid = 0.5 * (a + b)
            both = [j for j, bx in enumerate(route.corridor) if bx.contains(a)[0] and bx.contains(b)[0]]
            one = [j for j, bx in enumerate(route.corridor) if bx.contains(mid)[0]]
            near = int(np.argmin([bx.violation(mid)[0] for bx in route.corridor]))
            out.append(both[0] if both else one[0] if one else near)
    return np.asarray(out, dtype=np.int64)


class PathProblem:
    """The SOCP of the module docstring for one segment allocation, built once (h is a parameter).

    Parameters
    ----------
    route : RouteSpec
    segments : ndarray, shape (k-1,)
        Segments per leg (>= 2 each).
    a_max : float
        Point-mass acceleration bound [m/s^2].
    """

    def __init__(self, route: RouteSpec, segments: IntArray, a_max: float) -> None:
        self.route, self.segments, self.a_max = route, np.asarray(segments, dtype=np.int64), a_max
        n = int(self.segments.sum()) + 3
        W = route.positions
        P = cp.Variable((n, 3))
        self.P = P
        self.h2 = cp.Parameter(nonneg=True)
        self.hv = cp.Parameter(nonneg=True)
        cons = [
            P[0] == P[2],
            (P[0] + 2 * P[1]) / 3 == W[0],
            P[n - 1] == P[n - 3],
            (P[n - 3] + 2 * P[n - 2]) / 3 == W[-1],
        ]
        J = np.concatenate([[0], np.cumsum(self.segments)])
        for k in range(1, W.shape[0] - 1):
            j = int(J[k])
            q = (P[j] + 4 * P[j + 1] + P[j + 2]) / 6
            pt = route.points[k]
            if pt.stop:
                cons += [q == W[k], P[j] == P[j + 2]]
            else:
                cons.append(cp.norm(q - W[k]) <= (1 - TOL_MARGIN) * pt.tolerance)
        D2 = P[:-2] - 2 * P[1:-1] + P[2:]
        cons.append(cp.norm(D2, axis=1) <= a_max * self.h2)
        if route.limits.max_speed is not None:
            cons.append(cp.norm(P[1:] - P[:-1], axis=1) <= self.hv)
        boxes = assign_boxes(route, self.segments)
        for j, b in enumerate(boxes):
            reg = route.corridor[int(b)]
            cons.append(P[j : j + 4] @ reg.A.T <= np.tile(reg.b, (4, 1)))
        D3 = P[3:] - 3 * P[2:-1] + 3 * P[1:-2] - P[:-3]
        self.problem = cp.Problem(cp.Minimize(cp.sum_squares(D3)), cons)
        self.solves = 0

    def solve(self, h: float) -> FloatArray | None:
        """Control points (n, 3) [m] at knot spacing ``h`` [s], or None when infeasible (or solved inaccurately)."""
        self.h2.value = h * h
        self.hv.value = h * (self.route.limits.max_speed or 0.0)
        self.solves += 1
        try:
            with warnings.catch_warnings():  # an inaccurate or stopped solve counts as infeasible (below)
                warnings.simplefilter("ignore", UserWarning)
                warnings.simplefilter("ignore", RuntimeWarning)  # cvxpy evaluating the objective of such a solve
                self.problem.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            return None
        if self.problem.status != cp.OPTIMAL or self.P.value is None:
            return None
        return np.asarray(self.P.value, dtype=float)


def shortest_time_path(route: RouteSpec, segments: IntArray, a_max: float, h_hint: float) -> SplinePath:
    """The point-mass minimum-time B-spline path for one segment allocation (bisection on h).

    Parameters
    ----------
    route : RouteSpec
    segments : ndarray, shape (k-1,)
    a_max : float
        [m/s^2].
    h_hint : float
        A first guess of the knot spacing [s].

    Raises
    ------
    InfeasibleError
        No path satisfies the tolerances and the corridor at any speed.
    """
    prob = PathProblem(route, segments, a_max)
    hi = h_hint
    P = prob.solve(hi)
    for _ in range(12):
        if P is not None:
            break
        hi *= 4.0
        P = prob.solve(hi)
    if P is None:
        raise InfeasibleError(
            "no path passes every waypoint within its tolerance inside the corridor "
            "(the corridor boxes and the tolerance balls leave no room for a smooth path)"
        )
    lo = hi / 4.0
    while prob.solve(lo) is not None and lo > 1e-6:
        hi, lo = lo, lo / 4.0
    while hi - lo > _H_RTOL * hi:
        mid = 0.5 * (lo + hi)
        if prob.solve(mid) is None:
            lo = mid
        else:
            hi = mid
    h = hi * (1 + _H_RTOL)
    P = prob.solve(h)
    for _ in range(5):  # an inaccurate solve just above the boundary: step further away
        if P is not None:
            break
        h *= 1 + 4 * _H_RTOL
        P = prob.solve(h)
    if P is None:
        raise SolverError("the path SOCP failed just above its feasible knot spacing")
    return SplinePath(P, np.asarray(segments, dtype=np.int64), h, prob.solves)
