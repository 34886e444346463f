"""Route specs: the validated contents of a route file, as plain frozen dataclasses.

A route says *where the platform should pass*: waypoints in F_W (NED) [m] with
a tolerance [m] and an optional stop, the attitude at each (level, or the
waypoints' ZYX angles [rad]), an optional corridor (a union of axis-aligned
boxes, F_W [m]) and limits. :mod:`smqtool.planning.route_file` builds these specs
from the mapping :mod:`smqtool.io` reads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = ["ATTITUDES", "Box", "Region", "RouteLimits", "RoutePoint", "RouteSpec", "DEFAULT_TOLERANCE"]

#: Attitude modes of a route (``free``: the planner chooses pitch and roll, yaw 0;
#: :mod:`~smqtool.planning.free_attitude`).
ATTITUDES = ("level", "waypoints", "free")
#: Default pass tolerance of an interior waypoint [m].
DEFAULT_TOLERANCE = 0.05


@dataclass(frozen=True)
class RoutePoint:
    """One waypoint.

    Attributes
    ----------
    position : ndarray, shape (3,)
        F_W (NED) [m].
    ypr : ndarray, shape (3,)
        ZYX angles [yaw, pitch, roll] of the frame there [rad] (zeros when level).
    tolerance : float
        Pass within this distance [m] (0 for the first and last point and for stops).
    stop : bool
        The platform comes to rest there (passes it exactly).
    """

    position: FloatArray
    ypr: FloatArray
    tolerance: float
    stop: bool = False


@dataclass(frozen=True)
class Region:
    """A convex region of the corridor: ``A x <= b`` (an axis-aligned box is one with A = [I; -I]).

    Attributes
    ----------
    A : ndarray, shape (r, 3)
        Outward normals (F_W, unit length).
    b : ndarray, shape (r,)
        Offsets [m].
    """

    A: FloatArray
    b: FloatArray

    @staticmethod
    def box(lo: FloatArray, hi: FloatArray) -> Region:
        """The box ``lo <= x <= hi`` (each (3,), F_W [m])."""
        eye = np.eye(3)
        return Region(np.vstack([eye, -eye]), np.concatenate([hi, -lo]))

    def violation(self, x: FloatArray) -> FloatArray:
        """Largest ``A x - b`` of points ``x`` (m, 3) [m] (<= 0 inside)."""
        x = np.atleast_2d(x)
        return np.asarray((x @ self.A.T - self.b).max(axis=1))

    def contains(self, x: FloatArray, margin: float = 0.0) -> NDArray[np.bool_]:
        """Whether points ``x`` (m, 3) [m] are inside (``margin`` [m] of slack)."""
        return np.asarray(self.violation(x) <= margin)

    def vertices(self) -> FloatArray:
        """The corners of a bounded region, shape (v, 3) [m] (every triple of planes solved, kept when inside)."""
        out = []
        r = self.A.shape[0]
        for i in range(r):
            for j in range(i + 1, r):
                for k in range(j + 1, r):
                    M = self.A[[i, j, k]]
                    if abs(np.linalg.det(M)) < 1e-12:
                        continue
                    x = np.asarray(np.linalg.solve(M, self.b[[i, j, k]]), dtype=float)
                    if self.violation(x)[0] <= 1e-9:
                        out.append(x)
        return np.array(out).reshape(-1, 3)


Box = Region


@dataclass(frozen=True)
class RouteLimits:
    """Limits of a route: tracked point speed [m/s], body angular rate [rad/s] (None: none), safety in [0, 1)."""

    max_speed: float | None = None
    max_angular_rate: float | None = None
    safety: float = 0.1


@dataclass(frozen=True)
class RouteSpec:
    """A validated route file.

    Attributes
    ----------
    name, description : str
    point : str
        ``com`` or ``tool-tip`` (as in task files).
    attitude : str
        One of :data:`ATTITUDES`.
    points : tuple of RoutePoint
        At least 2; the route starts and ends at rest at the first and last.
    corridor : tuple of Region
        Empty: no corridor.
    limits : RouteLimits
    source : str
        File name for messages.
    """

    name: str
    description: str
    point: str
    attitude: str
    points: tuple[RoutePoint, ...]
    corridor: tuple[Region, ...]
    limits: RouteLimits
    source: str

    @property
    def positions(self) -> FloatArray:
        """Waypoint positions, shape (k, 3), F_W [m]."""
        return np.array([p.position for p in self.points])

    @property
    def tolerances(self) -> FloatArray:
        """Pass tolerances, shape (k,) [m]."""
        return np.array([p.tolerance for p in self.points])

    def corridor_violation(self, x: FloatArray) -> FloatArray:
        """Distance-like violation of points ``x`` (m, 3): min over regions of max(A x - b) [m] (<= 0: inside)."""
        x = np.atleast_2d(x)
        if not self.corridor:
            return np.full(x.shape[0], -np.inf)
        return np.asarray(np.min([r.violation(x) for r in self.corridor], axis=0))

    def in_corridor(self, x: FloatArray, margin: float = 0.0) -> NDArray[np.bool_]:
        """Whether points ``x`` (m, 3) [m] lie in the union of the regions (all True without a corridor)."""
        x = np.atleast_2d(x)
        if not self.corridor:
            return np.ones(x.shape[0], dtype=bool)
        return np.asarray(np.any([b.contains(x, margin) for b in self.corridor], axis=0))
