"""Distances to convex polytopes and polygons in R^3 (helpers of :mod:`smqtool.wrenchset.polytopes.polytope`).

Exact point-to-triangle closest points (vectorised), signed distances to a
3-D convex hull and to a convex polygon in its plane, and the one-sided
Hausdorff bound of an outer polytope over an inner one.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull

FloatArray = NDArray[np.float64]

__all__ = ["closest_point_triangles", "distance_to_hull", "distance_to_polygon", "hausdorff_bound"]


def closest_point_triangles(P: FloatArray, A: FloatArray, B: FloatArray, C: FloatArray) -> FloatArray:
    """Closest points on triangles ``ABC`` to points ``P`` (row-wise), shape (k, 3).

    Ericson, *Real-Time Collision Detection*, Section 5.1.5 (Voronoi regions of
    the vertices, edges and face), vectorised.
    """
    ab, ac, ap = B - A, C - A, P - A
    d1, d2 = np.sum(ab * ap, 1), np.sum(ac * ap, 1)
    bp = P - B
    d3, d4 = np.sum(ab * bp, 1), np.sum(ac * bp, 1)
    cp_ = P - C
    d5, d6 = np.sum(ab * cp_, 1), np.sum(ac * cp_, 1)
    vc, vb, va = d1 * d4 - d3 * d2, d5 * d2 - d1 * d6, d3 * d6 - d5 * d4
    with np.errstate(divide="ignore", invalid="ignore"):
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        den = 1.0 / (va + vb + vc)
        face = A + (vb * den)[:, None] * ab + (vc * den)[:, None] * ac
    conds = [
        (d1 <= 0) & (d2 <= 0),
        (d3 >= 0) & (d4 <= d3),
        (vc <= 0) & (d1 >= 0) & (d3 <= 0),
        (d6 >= 0) & (d5 <= d6),
        (vb <= 0) & (d2 >= 0) & (d6 <= 0),
        (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0),
    ]
    choices = [A, B, A + t_ab[:, None] * ab, C, A + t_ac[:, None] * ac, B + t_bc[:, None] * (C - B)]
    Q = np.select([c[:, None] for c in conds], choices, default=face)
    bad = ~np.all(np.isfinite(Q), axis=1)
    if bad.any():  # degenerate (zero-area) triangles: nearest point on their three edges
        Q[bad] = _closest_on_edges(P[bad], A[bad], B[bad], C[bad])
    return np.asarray(Q, dtype=float)


def _closest_on_edges(P: FloatArray, A: FloatArray, B: FloatArray, C: FloatArray) -> FloatArray:
    best = np.array(A, dtype=float, copy=True)
    bd = np.linalg.norm(P - A, axis=1)
    for S, T in ((A, B), (B, C), (C, A)):
        e = T - S
        t = np.clip(np.sum((P - S) * e, 1) / np.maximum(np.sum(e * e, 1), 1e-300), 0.0, 1.0)
        q = S + t[:, None] * e
        d = np.linalg.norm(P - q, axis=1)
        closer = d < bd
        best[closer], bd[closer] = q[closer], d[closer]
    return best


def distance_to_hull(V: FloatArray, hull: ConvexHull, chunk: int = 512) -> tuple[FloatArray, FloatArray]:
    """Exact distances from points V (k, 3) to a 3-D convex hull (0 inside), and the nearest points.

    The nearest point of a convex polytope to an outside point ``v`` lies on a
    facet *visible* from ``v`` (``a.v > b``): if it lies on a face where facets
    ``a_j`` meet, ``v - q`` is a non-negative combination of those ``a_j``, so
    ``a_j.(v - q) > 0`` for one of them. Only visible triangles are searched.

    Returns
    -------
    dist : ndarray, shape (k,)
    nearest : ndarray, shape (k, 3)
        Nearest points of the hull (``V`` itself for points inside).
    """
    pts = hull.points
    A, b = hull.equations[:, :3], -hull.equations[:, 3]
    tri = pts[hull.simplices]  # (t, 3, 3)
    out = np.zeros(len(V))
    near = np.array(V, dtype=float, copy=True)
    for s in range(0, len(V), chunk):
        Vc = V[s : s + chunk]
        rows, cols = np.nonzero(Vc @ A.T - b > 0)
        if rows.size == 0:
            continue
        Q = closest_point_triangles(Vc[rows], tri[cols, 0], tri[cols, 1], tri[cols, 2])
        d = np.linalg.norm(Vc[rows] - Q, axis=1)
        order = np.lexsort((d, rows))  # per row, the smallest distance first
        rows_s, first = np.unique(rows[order], return_index=True)
        out[s + rows_s] = d[order][first]
        near[s + rows_s] = Q[order][first]
    return out, near


def distance_to_polygon(V: FloatArray, ring: FloatArray) -> FloatArray:
    """Exact distances from points V (k, 2) to a convex polygon with CCW vertices ``ring`` (0 inside)."""
    A, Bv = ring, np.roll(ring, -1, axis=0)
    e = Bv - A
    nrm = np.column_stack([e[:, 1], -e[:, 0]])  # outward for a CCW ring
    inside = ((V[:, None, :] - A[None]) * nrm[None]).sum(axis=2).max(axis=1) <= 0
    t = np.clip(((V[:, None, :] - A[None]) * e[None]).sum(axis=2) / np.maximum((e * e).sum(axis=1), 1e-300), 0, 1)
    Q = A[None] + t[..., None] * e[None]
    d = np.linalg.norm(V[:, None, :] - Q, axis=2).min(axis=1)
    return np.where(inside, 0.0, d)


def hausdorff_bound(outer_vertices: FloatArray, inner: ConvexHull) -> float:
    """``max_v dist(v, inner)`` over outer vertices: the bound of the module docstring [unit].

    Parameters
    ----------
    outer_vertices : ndarray, shape (k, d), d in {2, 3}
    inner : scipy.spatial.ConvexHull of the same dimension d
    """
    if outer_vertices.shape[1] == 3:
        return float(distance_to_hull(outer_vertices, inner)[0].max())
    ring = inner.points[inner.vertices]  # scipy returns 2-D hull vertices counter-clockwise
    return float(distance_to_polygon(outer_vertices, ring).max())


# ---- construction ----------------------------------------------------------------------------
