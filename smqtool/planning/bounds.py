"""A lower bound on the duration of any trajectory that flies a route (docs/planning.md).

Relaxation: the tracked point is a point mass whose acceleration lies in the set A of
the CoM accelerations the shrunk sets allow at the route's attitude with the torque
requirement dropped (:mod:`~smqtool.planning.capability`; an attitude-free ball of
radius A_max when the attitude varies), from rest to rest through every tolerance ball
in order; the corridor and the speed limit are dropped (both can only make it faster).
Two bounds, the larger is reported:

* **3-D**: the speed changes at most at rate A_max = max |a| over A, and the curve is at
  least D long, D the shortest polyline through the balls in order (one SOCP). A 1-D
  double integrator covers at most A_max T^2 / 4 from rest to rest, so T >= 2 sqrt(D / A_max).
* **1-D, along directions e**: x_e(t) = e . x(t) obeys -h_A(-e) <= x_e_ddot <= h_A(e) (exact
  support function). It must reach at least M = max_k (e.W_k - delta_k) and at most
  m = min_k (e.W_k + delta_k); at its maximum and minimum it is at rest (an interior
  extremum of a C^1 motion), so T >= min over the two orders of the rest-to-rest legs
  x_0 -> M -> m -> x_K (or x_0 -> m -> M -> x_K), each leg d taking at least
  sqrt(2 d (1/a_acc + 1/a_dec)). Maximised over 400 directions (the bound holds for each).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from smqtool.errors import SolverError
from smqtool.model.platform import Platform
from smqtool.planning.capability import acceleration_bound, directional_bound
from smqtool.planning.route import RouteSpec

FloatArray = NDArray[np.float64]

__all__ = ["LowerBound", "lower_bound", "shortest_distance"]

#: Directions of the 1-D bound (a Fibonacci sphere).
_DIRECTIONS = 400


@dataclass(frozen=True)
class LowerBound:
    """The bound and what it is made of.

    Attributes
    ----------
    duration : float
        The larger of the two bounds [s].
    distance : float
        D, the shortest polyline through the tolerance balls [m].
    acceleration : float
        A_max [m/s^2].
    ball_bound, directional_bound : float
        The 3-D and the best 1-D bound [s].
    """

    duration: float
    distance: float
    acceleration: float
    ball_bound: float
    directional_bound: float


def shortest_distance(route: RouteSpec) -> float:
    """Length of the shortest polyline through the tolerance balls in order [m] (one SOCP)."""
    W, tol = route.positions, route.tolerances
    Q = cp.Variable(W.shape)
    prob = cp.Problem(cp.Minimize(cp.sum(cp.norm(Q[1:] - Q[:-1], axis=1))), [cp.norm(Q - W, axis=1) <= tol])
    prob.solve(solver=cp.CLARABEL)
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or prob.value is None:
        raise SolverError(f"the shortest-distance SOCP ended {prob.status}")
    return max(0.0, float(prob.value) * (1 - 1e-6))


def _leg(d: float, fwd: float, back: float) -> float:
    """Least time to move by ``d`` [m] from rest to rest, accelerating at most ``fwd`` and braking ``back`` [m/s^2]."""
    return math.sqrt(2.0 * abs(d) * (1.0 / fwd + 1.0 / back)) if d else 0.0


def _along(route: RouteSpec, e: FloatArray, up: float, down: float) -> float:
    """The 1-D bound along ``e`` (3,) with h_A(e) = ``up``, h_A(-e) = ``down`` [m/s^2] (module docstring)."""
    x = route.positions @ e
    tol = route.tolerances
    M = max(float(np.max(x - tol)), float(x[0]))
    m = min(float(np.min(x + tol)), float(x[0]))
    x0, xk = float(x[0]), float(x[-1])
    t_hi_first = _leg(M - x0, up, down) + _leg(M - m, down, up) + _leg(xk - m, up, down)
    t_lo_first = _leg(x0 - m, down, up) + _leg(M - m, up, down) + _leg(M - xk, down, up)
    return min(t_hi_first, t_lo_first)


def _fibonacci(n: int) -> FloatArray:
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = math.pi * (1.0 + math.sqrt(5.0)) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def lower_bound(platform: Platform, route: RouteSpec, ypr: FloatArray | None) -> LowerBound:
    """The bound of the module docstring at the constant attitude ``ypr`` (3,) [rad], or any attitude (None)."""
    S = route.limits.safety
    D = shortest_distance(route)
    A = acceleration_bound(platform, S, ypr)
    ball = 2.0 * math.sqrt(D / A)
    E = _fibonacci(_DIRECTIONS)
    up = directional_bound(platform, S, ypr, E)
    down = directional_bound(platform, S, ypr, -E)
    best = 0.0
    for k in range(E.shape[0]):
        if up[k] > 0 and down[k] > 0:
            best = max(best, _along(route, E[k], float(up[k]), float(down[k])))
    return LowerBound(max(ball, best), D, A, ball, best)
