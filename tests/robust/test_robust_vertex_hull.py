"""The exact vertex reduction of the robust figures: only the vertices of the hull of the vertex wrenches.

Every robust figure is a minimum over vertices of a function concave in the vertex's start wrench
(and affine in its offset), so it is attained at a vertex of the convex hull of the points; the
reduction (:func:`smqtool.robust.vertices.hull_rows`, used by ``figures._distinct``) must keep every
hull vertex, drop interior points where the set is a product, and keep everything when it cannot tell.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from smqtool.io import load_design
from smqtool.robust import figures as F
from smqtool.robust.uncertainty_file import load_uncertainty
from smqtool.robust.vertices import degraded, hover_wrenches, hull_rows, vertices
from smqtool.wrenchset.rays import FastRayShooter

_UP = np.array([0.0, 0, 1, 0, 0, 0])


def _unique_rows(X: np.ndarray) -> np.ndarray:
    _, first = np.unique(X, axis=0, return_index=True)
    return np.sort(first)


@pytest.fixture(scope="module")
def field():
    P = degraded(load_design("s4q-square").platform, load_uncertainty("field-conditions"))
    verts = vertices(load_uncertainty("field-conditions"))
    return P, verts, hover_wrenches(P, verts)


def test_a_product_set_keeps_exactly_the_products_of_its_projections_hull_vertices():
    rng = np.random.default_rng(5)
    A = rng.standard_normal((12, 3))  # some interior points in 3-d
    B = rng.standard_normal((7, 2))
    rows = [np.r_[a, b] for a, b in itertools.product(A, B)]
    X = np.array(rows)
    keep = hull_rows(X, ((0, 1, 2), (3, 4)))
    hull_a, hull_b = set(ConvexHull(A).vertices), set(ConvexHull(B).vertices)
    want = [i * len(B) + j for i, j in itertools.product(range(len(A)), range(len(B))) if i in hull_a and j in hull_b]
    np.testing.assert_array_equal(keep, want)
    assert len(keep) < len(X)
    assert set(ConvexHull(X).vertices) <= set(keep.tolist())  # every vertex of the full hull is kept


def test_a_set_that_is_not_a_product_is_kept_whole():
    rng = np.random.default_rng(6)
    X = rng.standard_normal((30, 4))
    np.testing.assert_array_equal(hull_rows(X, ((0, 1), (2, 3))), np.arange(30))


def test_flat_and_collinear_projections_keep_their_extreme_points():
    # the second group is collinear (1-d hull: its two ends) and the first planar in 3-d (a 2-d hull)
    sq = np.array([[0, 0, 1], [1, 0, 1], [0, 1, 1], [1, 1, 1], [0.5, 0.5, 1]], dtype=float)
    line = np.array([[0.0, 0.0], [0.5, 1.0], [1.0, 2.0]])
    X = np.array([np.r_[a, b] for a, b in itertools.product(sq, line)])
    keep = hull_rows(X, ((0, 1, 2), (3, 4)))
    want = [i * 3 + j for i in range(4) for j in (0, 2)]  # the square's corners times the line's ends
    np.testing.assert_array_equal(keep, want)


def test_field_conditions_are_reduced_and_the_minimum_of_every_ray_is_unchanged(field):
    P, verts, W_all = field
    n_distinct = len(_unique_rows(W_all))
    W, _, idx = F._distinct(W_all, np.zeros(len(W_all)))
    assert len(W) < n_distinct  # the hull drops interior disturbance corners (640 distinct -> 448)
    np.testing.assert_array_equal(W, W_all[idx])
    shoot = FastRayShooter(P)
    every = W_all[_unique_rows(W_all)]
    for a in (0.3, 2.5):  # the minimum of every distinct vertex's ray is at a kept one
        u = np.array([math.cos(a), math.sin(a), 0.2, 0, 0, 0])
        u /= np.linalg.norm(u)
        brute = min(shoot.bracket(S, u).value for S in every)
        got, k = F._min_over_vertices(shoot, W, u)
        assert got == pytest.approx(brute, rel=1e-8)
        assert shoot.bracket(W[k], u).value == pytest.approx(brute, rel=1e-8)


def test_the_payload_figure_with_its_offset_is_unchanged_by_the_reduction(field):
    P, verts, W_all = field
    weight = np.array([(v.mass_scale * P.mbar + v.payload_kg) * P.gravity for v in verts])
    lift = W_all.copy()
    lift[:, 2] += weight
    L, cL, _ = F._distinct(lift, weight)
    shoot = FastRayShooter(P)
    brute = min(shoot.bracket(S, _UP).value - c for S, c in zip(lift, weight, strict=True))
    got, _ = F._min_over_vertices(shoot, L, _UP, offset=cL, first=int(np.argmax(cL)))
    assert got == pytest.approx(brute, rel=1e-8, abs=1e-9)
