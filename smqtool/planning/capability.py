"""What the design can do for a point mass: a guaranteed acceleration (shapes the path), bounds (lower bound).

* :func:`guaranteed_acceleration`: the largest a such that every acceleration of size a
  (26 directions: the faces, edges and corners of a cube) is feasible at the given
  attitudes with zero angular acceleration, in the sets shrunk by the safety
  margin (bisection with the batch allocator). Only used to shape the path.
* :func:`acceleration_bound`: an upper bound on |x_ddot| of the CoM under the shrunk
  sets, the torque requirement dropped (a relaxation): the acceleration set
  {R f / mbar + g e3 : f in U_f} has support h(w) = h_{U_f}(R^T w) / mbar + g w_3; for a
  convex set containing 0 and directions covering the sphere to within an angle eps,
  max |a| <= max_k h(w_k) / cos(eps) (the farthest point a* is within eps of some w_k,
  and h(w_k) >= w_k . a* >= |a*| cos eps). Attitude-free (``level=False``): h_{U_f}(w) / mbar + g.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import allocate_batch
from smqtool.geometry.so3 import rot_from_ypr
from smqtool.model.platform import Platform
from smqtool.wrenchset.support import projection_support

FloatArray = NDArray[np.float64]

__all__ = ["acceleration_bound", "guaranteed_acceleration", "shrunk"]

#: Grid step of the direction grid of :func:`acceleration_bound` [rad] (its covering angle is at most this).
_GRID = math.radians(2.0)


def shrunk(platform: Platform, safety: float) -> Platform:
    """The platform with every thrust bound and cone half-angle times (1 - safety)."""
    qs = tuple(
        replace(q, max_thrust=q.max_thrust * (1 - safety), joint_range=q.joint_range * (1 - safety))
        for q in platform.quadrotors
    )
    return replace(platform, quadrotors=qs)


def _directions() -> FloatArray:
    d = np.array([[i, j, k] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1) if (i, j, k) != (0, 0, 0)])
    return np.asarray(d / np.linalg.norm(d, axis=1)[:, None], dtype=float)


def _feasible(P: Platform, R: FloatArray, D: FloatArray, a: FloatArray) -> NDArray[np.bool_]:
    """Whether accelerations ``a[k] D[k]`` (F_W) are feasible at attitude R with zero angular acceleration."""
    g, m = P.gravity, P.mbar
    f = m * (D * a[:, None] - g * np.array([0.0, 0.0, 1.0])) @ R  # mbar R^T (a d - g e3)
    U = np.column_stack([f, np.zeros_like(f)])
    return np.asarray(allocate_batch(P, U).feasible, dtype=bool)


def guaranteed_acceleration(platform: Platform, safety: float, ypr: FloatArray) -> float:
    """Largest a [m/s^2] feasible in 26 directions at every attitude of ``ypr`` (k, 3) [rad] (module docstring).

    Returns 0 when an attitude cannot even be held at rest.
    """
    P = shrunk(platform, safety)
    D = _directions()
    best = math.inf
    for angles in np.atleast_2d(ypr):
        R = rot_from_ypr(*angles)
        lo = np.zeros(D.shape[0])
        if not _feasible(P, R, D, lo).all():
            return 0.0
        hi = np.full(D.shape[0], 4.0 * platform.gravity)
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            ok = _feasible(P, R, D, mid)
            lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
        best = min(best, float(lo.min()))
    return best


def directional_bound(platform: Platform, safety: float, ypr: FloatArray | None, e: FloatArray) -> FloatArray:
    """h_A(e) [m/s^2]: the largest e . x_ddot over the acceleration set (torque dropped), for unit e (m, 3) in F_W.

    At attitude ``ypr`` (3,) [rad] exactly (support function); any attitude (None): the ball bound of
    :func:`acceleration_bound`.
    """
    if ypr is None:
        return np.full(np.atleast_2d(e).shape[0], acceleration_bound(platform, safety, None))
    P = shrunk(platform, safety)
    R = rot_from_ypr(*ypr)
    E = np.atleast_2d(e)
    return np.asarray(projection_support(P, E @ R, "force") / platform.mbar + platform.gravity * E[:, 2])


def acceleration_bound(platform: Platform, safety: float, ypr: FloatArray | None) -> float:
    """Upper bound on |x_ddot| [m/s^2] under the shrunk sets at attitude ``ypr`` (3,), or any attitude (None)."""
    P = shrunk(platform, safety)
    lat = np.arange(-math.pi / 2, math.pi / 2 + 1e-12, _GRID)
    lon = np.arange(0.0, 2 * math.pi, _GRID)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    W = np.column_stack([(np.cos(la) * np.cos(lo)).ravel(), (np.cos(la) * np.sin(lo)).ravel(), np.sin(la).ravel()])
    g, m = platform.gravity, platform.mbar
    if ypr is None:
        return float(projection_support(P, W, "force").max() / m + g) / math.cos(_GRID)
    R = rot_from_ypr(*ypr)
    h = projection_support(P, W @ R, "force") / m + g * W[:, 2]
    return float(h.max()) / math.cos(_GRID)
