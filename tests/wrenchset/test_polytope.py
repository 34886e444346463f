"""Inner/outer polytopes of the force and moment sets: containment, Hausdorff bound, known cases."""

import cvxpy as cp
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from smqtool.io import load_design
from smqtool.io.loader import bundled_designs
from smqtool.wrenchset.polytopes.force_moment_sets import DEFAULT_DIRECTIONS, feasible_sets, set_oracle
from smqtool.wrenchset.polytopes.polytope import (
    approximate_set,
    closest_point_triangles,
    distance_to_hull,
    fibonacci_sphere,
)
from tests.helpers import make_platform


@pytest.fixture(scope="module", params=bundled_designs())
def design_sets(request):
    P = load_design(request.param).platform
    return P, feasible_sets(P)


def _support_of_points(V, U):
    return (U @ V.T).max(axis=1)


def test_inner_vertices_satisfy_outer_halfspaces(design_sets):
    P, sets = design_sets
    for block in ("force", "moment"):
        s = sets.set(block)
        A, b = s.outer.halfspaces[:, :3], s.outer.halfspaces[:, 3]
        tol = 1e-9 * max(1.0, s.diameter)
        assert np.max(s.inner.vertices @ A.T - b) <= tol, (P.name, block)
        # and the outer vertices (from Qhull) satisfy their own half-spaces
        assert np.max(s.outer.vertices @ A.T - b) <= 1e-7 * max(1.0, s.diameter)


def test_default_hausdorff_bound_is_below_one_percent(design_sets):
    P, sets = design_sets
    for block in ("force", "moment"):
        s = sets.set(block)
        assert s.directions <= DEFAULT_DIRECTIONS
        assert 0 < s.relative_bound <= 0.01, (P.name, block, s.relative_bound)
        assert s.inner.measure <= s.outer.measure


def test_hausdorff_bound_against_support_sampling(design_sets):
    """d_H(P_in, P_out) = max_{|u|=1} h_out(u) - h_in(u): sampled, it never exceeds the bound."""
    P, sets = design_sets
    rng = np.random.default_rng(11)
    for block in ("force", "moment"):
        s = sets.set(block)
        if s.dimension < 2:
            continue
        u = rng.standard_normal((20000, 3)) @ s.basis @ s.basis.T
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        gap = _support_of_points(s.outer.vertices, u) - _support_of_points(s.inner.vertices, u)
        assert gap.max() <= s.hausdorff_bound * (1 + 1e-9) + 1e-12
        assert gap.max() >= 0.3 * s.hausdorff_bound  # the bound is not wildly pessimistic
        # exact true support lies between the two (closed form)
        orc = set_oracle(P, block)
        h, _ = orc(u[:2000])
        assert np.all(_support_of_points(s.inner.vertices, u[:2000]) <= h + 1e-9)
        assert np.all(h <= _support_of_points(s.outer.vertices, u[:2000]) + 1e-7)


def test_closest_point_on_triangle_against_a_qp():
    rng = np.random.default_rng(5)
    A, B, C = (rng.standard_normal((60, 3)) for _ in range(3))
    Pp = 2 * rng.standard_normal((60, 3))
    Q = closest_point_triangles(Pp, A, B, C)
    for k in range(60):
        lam = cp.Variable(3, nonneg=True)
        x = lam[0] * A[k] + lam[1] * B[k] + lam[2] * C[k]
        cp.Problem(cp.Minimize(cp.sum_squares(x - Pp[k])), [cp.sum(lam) == 1]).solve(solver=cp.CLARABEL)
        assert np.linalg.norm(Q[k] - Pp[k]) == pytest.approx(np.linalg.norm(x.value - Pp[k]), abs=1e-6)


def test_distance_to_hull_against_a_qp():
    rng = np.random.default_rng(8)
    pts = rng.standard_normal((80, 3))
    hull = ConvexHull(pts)
    V = 2.5 * rng.standard_normal((40, 3))
    d, near = distance_to_hull(V, hull)
    for k in range(40):
        lam = cp.Variable(len(pts), nonneg=True)
        prob = cp.Problem(cp.Minimize(cp.sum_squares(pts.T @ lam - V[k])), [cp.sum(lam) == 1])
        prob.solve(solver=cp.CLARABEL)
        assert d[k] == pytest.approx(np.sqrt(max(prob.value, 0.0)), abs=1e-5)
        assert np.linalg.norm(near[k] - V[k]) == pytest.approx(d[k], abs=1e-12)


def test_single_quadrotor_force_set_is_its_sector():
    phi, R = np.radians(32.0), 11.8
    P = make_platform(np.zeros((1, 3)), joint_range_deg=32.0, max_thrust=R)
    s = approximate_set(set_oracle(P, "force"), 1000, "force", "N", "closed-form")
    assert s.dimension == 3
    vol = 2.0 / 3.0 * np.pi * R**3 * (1 - np.cos(phi))  # volume of a spherical sector
    assert s.inner.measure <= vol <= s.outer.measure
    assert s.outer.measure - s.inner.measure < 0.01 * vol
    # every inner vertex is a point of -K: |x| <= R and the angle to -e3 is <= phi
    x = s.inner.vertices
    r = np.linalg.norm(x, axis=1)
    assert np.all(r <= R * (1 + 1e-12))
    assert np.all(-x[:, 2] >= r * np.cos(phi) - 1e-9)
    # the sector's own diameter: max(2 R sin(phi), R) -> here 2 R sin 32 deg > R
    assert s.diameter == pytest.approx(max(2 * R * np.sin(phi), R), rel=1e-3)


def test_narrow_cones_give_a_segment_of_length_n_lambda_bar():
    n, R = 3, 11.8
    pos = np.array([[0.5, 0, 0], [-0.25, 0.4, 0], [-0.25, -0.4, 0]])
    for phi_deg in (0.5, 0.05):
        s = approximate_set(
            set_oracle(make_platform(pos, joint_range_deg=phi_deg, max_thrust=R), "force"),
            400,
            "force",
            "N",
            "closed-form",
        )
        assert s.dimension == 3
        assert s.diameter == pytest.approx(n * R, rel=1e-4)
        # all points within n R sin(phi) of the segment from 0 to -n R e3 (outer: up to the bound more)
        width = n * R * np.sin(np.radians(phi_deg))
        assert np.max(np.linalg.norm(s.inner.vertices[:, :2], axis=1)) <= width + 1e-9
        assert np.max(np.linalg.norm(s.outer.vertices[:, :2], axis=1)) <= width + s.hausdorff_bound + 1e-9
    s = approximate_set(
        set_oracle(make_platform(pos, joint_range_deg=1e-8, max_thrust=R), "force"), 200, "force", "N", "closed-form"
    )
    assert s.dimension == 1 and s.measure_name == "length"
    assert s.inner.measure == pytest.approx(n * R, rel=1e-9)
    assert np.allclose(np.sort(s.inner.vertices[:, 2]), [-n * R, 0.0], atol=1e-6)


@pytest.mark.parametrize("name", ["s2q-prototype", "collinear-3q"])
def test_collinear_designs_have_a_planar_moment_set_normal_to_the_line(name):
    P = load_design(name).platform
    s = feasible_sets(P, directions=400).moment
    assert s.dimension == 2 and s.measure_name == "area"
    line = P.d[-1] - P.d[0]
    assert abs(abs(s.normal @ line) / np.linalg.norm(line) - 1) < 1e-9
    # polygon vertices lie in the plane n.x = c, and the plane passes through 0 (moment of Lambda = 0)
    assert np.allclose(s.inner.vertices @ s.normal, 0.0, atol=1e-9)
    assert s.inner.measure <= s.outer.measure


def test_fully_actuated_moment_set_is_solid():
    assert feasible_sets(load_design("s3q-prototype").platform, directions=200).moment.dimension == 3


def test_uniform_directions_only_when_refine_is_zero():
    P = load_design("s3q-prototype").platform
    a = approximate_set(set_oracle(P, "moment"), 300, "moment", "N m", "closed-form", refine=0)
    b = approximate_set(set_oracle(P, "moment"), 300, "moment", "N m", "closed-form", refine=4)
    assert a.directions == b.directions == 300
    assert b.hausdorff_bound < a.hausdorff_bound  # refinement pays off at equal cost


def test_socp_path_and_hover_slice():
    P = load_design("s3q-prototype").platform
    cf = feasible_sets(P, directions=300)
    so = feasible_sets(P, directions=120, method="socp")
    for block in ("force", "moment"):
        A, b = cf.set(block).outer.halfspaces[:, :3], cf.set(block).outer.halfspaces[:, 3]
        assert np.max(so.set(block).inner.vertices @ A.T - b) <= 1e-6
    # for this symmetric design (frame CoM at the centroid, equal masses) any force is made
    # with zero moment by equal thrust vectors, so the hover force slice equals U_f
    sl = feasible_sets(P, directions=150, slice="hover")
    s, c = sl.force, cf.force
    assert np.max(s.inner.vertices @ c.outer.halfspaces[:, :3].T - c.outer.halfspaces[:, 3]) <= 1e-6
    assert np.max(c.inner.vertices @ s.outer.halfspaces[:, :3].T - s.outer.halfspaces[:, 3]) <= 1e-6
    # the moment slice at G's force is strictly smaller than the projection U_tau
    assert sl.moment.outer.measure < cf.moment.inner.measure


def test_fibonacci_directions_are_unit_and_spread():
    W = fibonacci_sphere(500)
    assert np.allclose(np.linalg.norm(W, axis=1), 1.0)
    assert np.linalg.norm(W.mean(axis=0)) < 1e-2
