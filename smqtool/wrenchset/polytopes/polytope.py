"""Inner and outer polytopes of a compact convex set known by its support function.

Given a convex set ``C`` in R^3 (the force set U_f, the moment set U_tau or a
slice of them) through a *support oracle* ``w -> (h_C(w), x_C(w))`` -- the
support value and a maximiser -- and directions ``w_1..w_N``:

* the **inner polytope** ``P_in = conv{x_C(w_k)}``. Each ``x_C(w_k)`` is a
  point of ``C`` (the Minkowski sum of sector support points, docs/conventions.md,
  Section 3, or an SOCP solution), so ``P_in`` is inside ``C``;
* the **outer polytope** ``P_out = {x : w_k.x <= h_C(w_k), k = 1..N}``: every
  half-space supports ``C``, so ``C`` is inside ``P_out``;
* the **Hausdorff bound** ``eps = max_{v in vert(P_out)} dist(v, P_in)``.

Why ``eps`` bounds the error: ``P_in ⊂ C ⊂ P_out``, so every point of ``C``
(and of ``P_out``) is within ``sup_{x in P_out} dist(x, P_in)`` of ``P_in``, and
every point of ``P_in`` is in ``C``. Hence ``d_H(P_in, C) <= eps`` and
``d_H(C, P_out) <= d_H(P_in, P_out) = eps``. The supremum is attained at a
vertex of ``P_out`` because ``dist(., P_in)`` is convex. ``dist(v, P_in)`` is
computed exactly: 0 when ``v`` satisfies every facet inequality of ``P_in``,
else the distance to the nearest boundary triangle (polygon edge in 2-D),
using the closed-form closest point on a triangle (Ericson, *Real-Time
Collision Detection*, Section 5.1.5) on KD-tree-pruned candidate triangles.

Degenerate sets are detected, not crashed on: the support points' SVD gives
candidate normals, and the set is flat along ``n`` when its exact width
``h(n) + h(-n)`` vanishes (relative to the largest width). A planar set (the
S2Q moment set, whose normal is along ``d_2 - d_1``) is then built as a polygon
in its plane from directions on the circle, a collinear one as a segment and a
single point as itself; areas/lengths replace volumes. The widths along the
flat directions (zero for an exactly flat set) are added to the bound, so it
stays a proven bound when a set is only nearly flat.

Differences to the paper: the paper draws the sets of Fig. 4 without saying
how; here they come with an explicit, computed error bound.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError
from scipy.spatial.distance import pdist

from smqtool.errors import ArgumentError, SolverError
from smqtool.wrenchset.polytopes.distances import (
    closest_point_triangles,
    distance_to_hull,
    distance_to_polygon,
    hausdorff_bound,
)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
#: A support oracle: directions (m, 3) -> (values (m,), support points (m, 3)).
Oracle = Callable[[FloatArray], tuple[FloatArray, FloatArray]]

__all__ = [
    "FLAT_ATOL",
    "FLAT_RTOL",
    "Polytope",
    "SetApproximation",
    "approximate_set",
    "circle_directions",
    "closest_point_triangles",
    "distance_to_hull",
    "distance_to_polygon",
    "fibonacci_sphere",
    "hausdorff_bound",
]

#: A set is flat along n when its width there is below this fraction of its largest width
#: plus FLAT_ATOL (absolute, in the set's unit: covers a single point and SOCP round-off).
FLAT_RTOL = 1e-7
FLAT_ATOL = 1e-8
_MEASURES = {3: "volume", 2: "area", 1: "length", 0: "point"}


def fibonacci_sphere(n: int) -> FloatArray:
    """``n`` nearly uniform unit directions on the sphere (Fibonacci lattice), shape (n, 3)."""
    if n < 4:
        raise ArgumentError("n", "need at least 4 directions on the sphere")
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    r = np.sqrt(np.maximum(1.0 - z * z, 0.0))
    a = np.pi * (3.0 - np.sqrt(5.0)) * k
    return np.column_stack([r * np.cos(a), r * np.sin(a), z])


def circle_directions(n: int) -> FloatArray:
    """``n`` equally spaced unit directions on the circle, shape (n, 2)."""
    if n < 3:
        raise ArgumentError("n", "need at least 3 directions on the circle")
    a = 2.0 * np.pi * np.arange(n) / n
    return np.column_stack([np.cos(a), np.sin(a)])


@dataclass(frozen=True)
class Polytope:
    """A convex polytope embedded in R^3 (possibly flat).

    Attributes
    ----------
    vertices : ndarray, shape (v, 3)
        Vertices, F_O [N or N m].
    faces : ndarray of int, shape (f, 3)
        Triangles (indices into ``vertices``) of the boundary, outward oriented;
        a flat polygon is fan-triangulated (both sides are the same triangles);
        empty for a segment or a point.
    halfspaces : ndarray, shape (h, 4)
        Rows ``[a_1, a_2, a_3, b]`` meaning ``a.x <= b`` [a unit-free, b in N or N m].
        A flat polytope also carries ``n.x <= c`` and ``-n.x <= -c`` for its plane.
    measure : float
        Volume [unit^3], area [unit^2], length [unit] or 0 for a point, by dimension.
    """

    vertices: FloatArray
    faces: IntArray
    halfspaces: FloatArray
    measure: float


@dataclass(frozen=True)
class SetApproximation:
    """Inner and outer polytopes of a 3-D convex set, with their Hausdorff bound.

    Attributes
    ----------
    name : str
        ``"force"``, ``"moment"``, ``"force | moment fixed"``, ...
    unit : str
        ``"N"`` or ``"N m"``.
    dimension : int
        Affine dimension (3 solid, 2 planar, 1 segment, 0 point).
    origin : ndarray, shape (3,)
        A point of the affine hull [unit]; with ``basis`` the set is ``origin + basis @ y``.
    basis : ndarray, shape (3, dimension)
        Orthonormal basis of the affine hull's directions, F_O.
    normal : ndarray, shape (3,) or None
        Unit normal of the plane when ``dimension == 2``.
    directions : int
        Support directions used (on the sphere for a solid, on the circle for a polygon).
    inner, outer : Polytope
        ``inner ⊂ set ⊂ outer``.
    hausdorff_bound : float
        ``eps >= d_H(inner, set)`` and ``>= d_H(set, outer)`` [unit] (module docstring).
    diameter : float
        Diameter of ``inner`` [unit] (a lower bound of the set's diameter).
    method : str
        ``"closed-form"`` or ``"socp"``.
    """

    name: str
    unit: str
    dimension: int
    origin: FloatArray
    basis: FloatArray
    normal: FloatArray | None
    directions: int
    inner: Polytope
    outer: Polytope
    hausdorff_bound: float
    diameter: float
    method: str

    @property
    def measure_name(self) -> str:
        """``volume``, ``area``, ``length`` or ``point``."""
        return _MEASURES[self.dimension]

    @property
    def relative_bound(self) -> float:
        """Hausdorff bound over the diameter (0 for a point)."""
        return self.hausdorff_bound / self.diameter if self.diameter > 0 else 0.0


# ---- exact point-to-polytope distances -------------------------------------------------------
def _dedupe(X: FloatArray, scale: float) -> FloatArray:
    key = np.round(X / (1e-9 * max(scale, 1e-300)))
    _, idx = np.unique(key, axis=0, return_index=True)
    return X[np.sort(idx)]


def _oriented_faces(hull: ConvexHull) -> IntArray:
    """Hull triangles with outward orientation (scipy does not orient them)."""
    s = hull.simplices.copy()
    P = hull.points
    nrm = np.cross(P[s[:, 1]] - P[s[:, 0]], P[s[:, 2]] - P[s[:, 0]])
    flip = np.sum(nrm * hull.equations[:, :3], axis=1) < 0
    s[flip] = s[flip][:, [0, 2, 1]]
    return np.asarray(s, dtype=np.int64)


def _reindex(hull: ConvexHull, faces: IntArray) -> tuple[FloatArray, IntArray]:
    """Keep only the hull's vertices and renumber ``faces`` accordingly."""
    verts = hull.vertices
    remap = -np.ones(len(hull.points), dtype=np.int64)
    remap[verts] = np.arange(len(verts))
    return np.asarray(hull.points[verts], dtype=float), remap[faces]


def _hulls(W: FloatArray, h: FloatArray, X: FloatArray, scale: float) -> tuple[ConvexHull, ConvexHull]:
    """Qhull hulls of the inner polytope (support points) and the outer one (half-spaces)."""
    try:
        inner_h = ConvexHull(_dedupe(X, scale))
        centre = inner_h.points[inner_h.vertices].mean(axis=0)
        hs = HalfspaceIntersection(np.column_stack([W, -h]), centre)
        outer_h = ConvexHull(_dedupe(hs.intersections, scale))
    except QhullError as exc:
        raise SolverError(f"convex hull failed on the support points: {str(exc).splitlines()[0]}") from None
    return inner_h, outer_h


def _solid(
    oracle: Oracle, n_dir: int, W: FloatArray, h: FloatArray, X: FloatArray, scale: float, rounds: int
) -> tuple[Polytope, Polytope, float, float, int]:
    """Inner/outer polytopes of a full-dimensional 3-D set, refined where the gap is largest.

    ``W`` holds the first (uniform) directions; ``rounds`` refinement rounds
    then add directions up to ``n_dir`` in total: for the outer vertices ``v``
    farthest from the inner polytope, with ``q`` their nearest inner point, the
    new direction is ``(v - q) / |v - q|`` (the sandwich algorithm's cut).
    """
    n_add = n_dir - len(W)
    for r in range(rounds + 1):
        inner_h, outer_h = _hulls(W, h, X, scale)
        ov = outer_h.points[outer_h.vertices]
        dist, near = distance_to_hull(ov, inner_h)
        if r == rounds or len(W) >= n_dir:
            break
        k = min(int(np.ceil(n_add / rounds)), n_dir - len(W), int(np.sum(dist > 0)))
        if k == 0:
            break
        idx = np.argsort(-dist)[:k]
        Wn = (ov[idx] - near[idx]) / dist[idx, None]
        hn, Xn = oracle(Wn)
        W, h, X = np.vstack([W, Wn]), np.concatenate([h, hn]), np.vstack([X, Xn])
    iv, ifaces = _reindex(inner_h, _oriented_faces(inner_h))
    ov2, ofaces = _reindex(outer_h, _oriented_faces(outer_h))
    inner = Polytope(
        iv, ifaces, np.column_stack([inner_h.equations[:, :3], -inner_h.equations[:, 3]]), float(inner_h.volume)
    )
    outer = Polytope(ov2, ofaces, np.column_stack([W, h]), float(outer_h.volume))
    return inner, outer, float(dist.max()), float(pdist(iv).max()), len(W)


def _fan(k: int) -> IntArray:
    return np.column_stack([np.zeros(k - 2, dtype=np.int64), np.arange(1, k - 1), np.arange(2, k)])


def _planar(
    oracle: Oracle, n_dir: int, normal: FloatArray, E: FloatArray, scale: float
) -> tuple[FloatArray, Polytope, Polytope, float, float]:
    """Polygon in the plane ``{x : n.x = c}`` spanned by the columns of E (3, 2)."""
    c = float(oracle(normal[None])[0][0])
    origin = c * normal
    u = circle_directions(n_dir)
    W3 = u @ E.T
    h, X = oracle(W3)
    Y = X @ E  # plane coordinates (origin has none: origin is along the normal)
    try:
        inner_h = ConvexHull(_dedupe(Y, scale))
        hs = HalfspaceIntersection(np.column_stack([u, -h]), inner_h.points[inner_h.vertices].mean(axis=0))
        outer_h = ConvexHull(_dedupe(hs.intersections, scale))
    except QhullError as exc:
        raise SolverError(f"polygon hull failed on the support points: {str(exc).splitlines()[0]}") from None
    ring_in, ring_out = inner_h.points[inner_h.vertices], outer_h.points[outer_h.vertices]
    plane = np.array([[*normal, c], [*(-normal), -c]])
    in_hs = np.column_stack([inner_h.equations[:, :2] @ E.T, -inner_h.equations[:, 2]])
    inner = Polytope(origin + ring_in @ E.T, _fan(len(ring_in)), np.vstack([in_hs, plane]), float(inner_h.volume))
    outer = Polytope(
        origin + ring_out @ E.T,
        _fan(len(ring_out)),
        np.vstack([np.column_stack([W3, h]), plane]),
        float(outer_h.volume),
    )
    return origin, inner, outer, hausdorff_bound(ring_out, inner_h), float(pdist(ring_in).max())


def _degenerate(
    oracle: Oracle,
    X: FloatArray,
    Vt: FloatArray,
    flat: NDArray[np.bool_],
    dim: int,
    thickness: float,
    kw: dict[str, Any],
) -> SetApproximation:
    """The set of a 1-D (segment) or 0-D (point) approximation (see :func:`approximate_set`)."""
    if dim == 1:
        e = Vt[np.flatnonzero(~flat)[0]]
        o = X.mean(axis=0) - (X.mean(axis=0) @ e) * e
        hi, lo = float(oracle(e[None])[0][0]), -float(oracle(-e[None])[0][0])
        seg = np.array([o + lo * e, o + hi * e])
        hsp = np.array([[*e, hi], [*(-e), -lo]])
        poly = Polytope(seg, np.zeros((0, 3), dtype=np.int64), hsp, hi - lo)
        return SetApproximation(
            dimension=1,
            origin=o,
            basis=e[:, None],
            normal=None,
            inner=poly,
            outer=poly,
            hausdorff_bound=thickness,
            diameter=hi - lo,
            **kw,
        )
    pt = X.mean(axis=0)
    poly = Polytope(pt[None], np.zeros((0, 3), dtype=np.int64), np.zeros((0, 4)), 0.0)
    return SetApproximation(
        dimension=0,
        origin=pt,
        basis=np.zeros((3, 0)),
        normal=None,
        inner=poly,
        outer=poly,
        hausdorff_bound=thickness,
        diameter=0.0,
        **kw,
    )


def approximate_set(oracle: Oracle, n_dir: int, name: str, unit: str, method: str, refine: int = 4) -> SetApproximation:
    """Inner and outer polytopes and the Hausdorff bound of a convex set in R^3.

    Parameters
    ----------
    oracle : callable
        ``W (m, 3) -> (h (m,), X (m, 3))``: support values and support points.
    n_dir : int
        Number of support directions (sphere for a solid set, circle for a planar one).
    name, unit, method : str
        Labels stored on the result (see :class:`SetApproximation`).

    Returns
    -------
    SetApproximation

    Raises
    ------
    ValueError
        ``n_dir`` below 4.
    SolverError
        Qhull fails on the samples (reported, never hidden).
    """
    if n_dir < 4:
        raise ArgumentError("directions", "need at least 4 support directions")
    W = fibonacci_sphere(n_dir if refine == 0 else max(4, n_dir // 2))
    h, X = oracle(W)
    Xc = X - X.mean(axis=0)
    _, _, Vt = np.linalg.svd(Xc, full_matrices=True)
    hp, _ = oracle(Vt)
    hm, _ = oracle(-Vt)
    widths = hp + hm  # exact widths along the principal axes of the support points
    scale = float(max(np.max(np.abs(X)), 1e-300))
    flat = widths <= FLAT_RTOL * float(widths.max()) + FLAT_ATOL
    dim = int(np.sum(~flat))
    # The set lies within this distance of the flat model (plane, line, point): added to the bound.
    thickness = float(np.sqrt(np.sum(np.maximum(widths[flat], 0.0) ** 2)))
    kw: dict[str, Any] = {"name": name, "unit": unit, "directions": n_dir, "method": method}
    if dim == 3:
        inner, outer, eps, diam, used = _solid(oracle, n_dir, W, h, X, scale, refine)
        kw["directions"] = used
        return SetApproximation(
            dimension=3,
            origin=np.zeros(3),
            basis=np.eye(3),
            normal=None,
            inner=inner,
            outer=outer,
            hausdorff_bound=eps,
            diameter=diam,
            **kw,
        )
    if dim == 2:
        keep = np.flatnonzero(~flat)
        E = Vt[keep].T
        normal = Vt[np.flatnonzero(flat)[0]]
        normal = normal * np.sign(normal[np.argmax(np.abs(normal))])
        origin, inner, outer, eps, diam = _planar(oracle, n_dir, normal, E, scale)
        return SetApproximation(
            dimension=2,
            origin=origin,
            basis=E,
            normal=normal,
            inner=inner,
            outer=outer,
            hausdorff_bound=eps + thickness,
            diameter=diam,
            **kw,
        )
    return _degenerate(oracle, X, Vt, flat, dim, thickness, kw)
