"""The joint cone |tilt| <= phi as a polygon of half-planes in the hinge space (q1, q2) of the MJCF model.

MuJoCo has no cone limit: the MJCF model (:mod:`smqtool.simulation.plants.mjcf`)
builds each spherical joint from two tilt hinges (q1, q2) and a free yaw hinge,
whose thrust-axis tilt is ``acos(cos q1 cos q2)``, and limits (q1, q2) to the
polygon :func:`cone_polygon` returns, as fixed-tendon limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from smqtool.errors import ArgumentError

FloatArray = NDArray[np.float64]

__all__ = ["CONE_FITS", "MAX_CONE_SIDES", "ConePolygon", "cone_polygon"]

#: Accepted values of ``cone_fit``.
CONE_FITS = ("inscribed", "circumscribed")
#: Most sides of a joint-cone polygon (each pair is a MuJoCo joint limit; 16 is the default).
MAX_CONE_SIDES = 1024


@dataclass(frozen=True)
class ConePolygon:
    """The joint cone as half-planes in hinge space (q1, q2).

    Attributes
    ----------
    normals : ndarray, shape (K/2, 2)
        Unit normals n_k; the allowed set is ``-c_k <= n_k . (q1, q2) <= c_k``.
    limits : ndarray, shape (K/2,)
        c_k [rad] (the fixed tendon's range is ``[-c_k, c_k]``).
    tilt_min, tilt_max : float
        Smallest and largest tilt ``acos(cos q1 cos q2)`` on the polygon's
        boundary [rad]: the stop engages somewhere between them. Inscribed:
        ``tilt_max = phi``; circumscribed: ``tilt_min = phi``.
    """

    normals: FloatArray
    limits: FloatArray
    tilt_min: float
    tilt_max: float


def _boundary_radius(phi: float, beta: float) -> float:
    """Radius r of the true cone boundary cos(r cos b) cos(r sin b) = cos(phi) in hinge space, direction b."""
    c, s = math.cos(beta), math.sin(beta)
    hi = 0.5 * math.pi / max(abs(c), abs(s)) * (1.0 - 1e-12)
    return float(brentq(lambda r: math.cos(r * c) * math.cos(r * s) - math.cos(phi), 0.0, hi, xtol=1e-15))


def cone_polygon(phi: float, sides: int = 16, fit: str = "inscribed") -> ConePolygon:
    """Polygon approximation of the cone tilt <= phi in hinge space (q1, q2).

    The exact set ``cos q1 cos q2 >= cos phi`` is convex (log cos is concave)
    and symmetric under q -> -q. ``inscribed``: the vertices lie on its
    boundary at ``beta_j = 2 pi j / K``, so the stop never lets the tilt exceed
    phi but may engage up to ``phi - tilt_min`` early (roughly
    ``phi (1 - cos(pi/K))``; for phi = 32 deg: 2.40 deg at K = 8, 0.64 at 16,
    0.17 at 32). ``circumscribed``: the edges touch the boundary at
    ``beta_j = 2 pi (j + 1/2) / K``, so no tilt below phi is blocked but the
    tilt may reach ``tilt_max`` (roughly ``phi (1/cos(pi/K) - 1)``; 2.70 deg
    at K = 8, 0.67 at 16, 0.17 at 32). The exact figures are returned.

    Parameters
    ----------
    phi : float
        Cone half-angle [rad], in (0, pi/2).
    sides : int
        Number of half-planes K (even, >= 8).
    fit : {'inscribed', 'circumscribed'}

    Returns
    -------
    ConePolygon
    """
    if not 0.0 < phi < 0.5 * math.pi:
        raise ArgumentError("joint_range", f"must be in (0, 90) deg, got {math.degrees(phi):g}")
    if sides < 8 or sides % 2 or sides > MAX_CONE_SIDES:
        shown = f"{sides}" if abs(sides) < 10**12 else f"an integer of {len(str(abs(sides)))} digits"
        raise ArgumentError("cone_sides", f"must be an even number in [8, {MAX_CONE_SIDES}], got {shown}")
    if fit not in CONE_FITS:
        raise ArgumentError("cone_fit", f"one of {', '.join(CONE_FITS)}, got {fit!r}")
    K = int(sides)
    if fit == "inscribed":
        beta = 2.0 * math.pi * np.arange(K + 1) / K
        v = np.array([_boundary_radius(phi, b) * np.array([math.cos(b), math.sin(b)]) for b in beta])
        edge = v[1:] - v[:-1]
        normals = np.stack([edge[:, 1], -edge[:, 0]], axis=1)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        limits = np.sum(normals * v[:-1], axis=1)
    else:
        beta = 2.0 * math.pi * (np.arange(K) + 0.5) / K
        pts = np.array([_boundary_radius(phi, b) * np.array([math.cos(b), math.sin(b)]) for b in beta])
        normals = np.tan(pts)  # gradient of -(log cos q1 + log cos q2), outward
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        limits = np.sum(normals * pts, axis=1)
    normals, limits = normals[: K // 2], limits[: K // 2]
    tmin, tmax = _polygon_tilt_range(normals, limits)
    return ConePolygon(normals=normals, limits=limits, tilt_min=tmin, tilt_max=tmax)


def _polygon_tilt_range(normals: FloatArray, limits: FloatArray, samples: int = 4096) -> tuple[float, float]:
    """Min and max tilt on the boundary of {|n_k . q| <= c_k}, by rays from the origin (dense sampling)."""
    a = 2.0 * np.pi * np.arange(samples) / samples
    u = np.stack([np.cos(a), np.sin(a)], axis=1)
    proj = np.abs(u @ normals.T)  # (samples, K/2)
    r = np.min(limits[None, :] / np.maximum(proj, 1e-300), axis=1)
    q = u * r[:, None]
    tilt = np.arccos(np.clip(np.cos(q[:, 0]) * np.cos(q[:, 1]), -1.0, 1.0))
    return float(tilt.min()), float(tilt.max())
