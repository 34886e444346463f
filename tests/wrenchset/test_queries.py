"""Membership, wrench margins and block margins against independent computations."""

import cvxpy as cp
import numpy as np
import pytest

from smqtool.allocation.socp_cvxpy import cone_constraints
from smqtool.io import load_design
from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets
from smqtool.wrenchset.queries import block_margin, classify, contains, summarise, wrench_margin
from smqtool.wrenchset.reference.cvxpy_rays import RayShooter, hover_margin


@pytest.fixture(scope="module", params=["s3q-prototype", "s2q-prototype"])
def proto(request):
    P = load_design(request.param).platform
    return P, feasible_sets(P, directions=600)


def _scaled_distance_to_U(P, U0):
    """Independent: min |D^-1 (U - U0)| over U in the feasible set (an SOCP)."""
    L = P.characteristic_length
    Dinv = np.diag([1, 1, 1, 1 / L, 1 / L, 1 / L])
    lam = cp.Variable(3 * P.n)
    U = -(P.B @ lam)
    prob = cp.Problem(cp.Minimize(cp.norm(Dinv @ (U - U0))), cone_constraints(P, lam))
    prob.solve(solver=cp.CLARABEL)
    return float(prob.value)


def test_G_is_inside_both_prototypes(proto):
    P, sets = proto
    G = P.G()
    assert contains(P, G)
    rep = summarise(P, sets)
    m = rep.hover_margin
    assert m.value > 0 and m.off_subspace < 1e-12
    assert rep.G_feasible and rep.G_in_interior
    assert rep.full_dimensional == (P.n >= 3)
    for block in ("force", "moment"):
        bm = block_margin(sets.set(block), sets.G_block(block))
        assert bm.inside and bm.lower <= bm.upper
        assert bm.upper - bm.lower <= sets.set(block).hausdorff_bound + 1e-9


def test_wrench_margin_is_the_ray_length_along_its_direction(proto):
    P, _ = proto
    G = P.G()
    m = wrench_margin(P, G)
    assert m.value == pytest.approx(hover_margin(P).value, rel=1e-6)
    D = np.diag([1, 1, 1, m.length, m.length, m.length])
    shoot = RayShooter(P)
    assert shoot(G, D @ m.direction) == pytest.approx(m.value, rel=1e-4)
    # the ball of that radius is inside: rays along random directions of the actuated subspace are longer
    rng = np.random.default_rng(2)
    U, s, _ = np.linalg.svd(P.B)
    r = int(np.sum(s > 1e-9 * s[0]))
    for _ in range(15):
        w = np.linalg.inv(D) @ U[:, :r] @ rng.standard_normal(r)
        w /= np.linalg.norm(w)
        assert shoot(G, D @ w) >= m.value * (1 - 1e-6)


def test_margin_of_an_outside_wrench_is_minus_its_distance(proto):
    P, _ = proto
    U0 = P.G() + np.array([0.0, 0.0, -40.0, 0.0, 0.0, 0.0])  # far more lift than available
    assert not contains(P, U0)
    m = wrench_margin(P, U0)
    assert m.value == pytest.approx(-_scaled_distance_to_U(P, U0), rel=1e-4)


def test_off_subspace_wrench_is_infeasible_with_pythagoras():
    P = load_design("s2q-prototype").platform
    U0 = P.G() + np.array([0, 0, 0, 0.5, 0, 0])  # roll moment about the bar: unactuated
    m = wrench_margin(P, U0)
    assert m.off_subspace > 0 and m.value < 0
    assert not contains(P, U0)
    assert m.value == pytest.approx(-_scaled_distance_to_U(P, U0), rel=1e-4)


def test_force_margin_of_G_has_a_hand_value():
    """U_f of the S3Q is -3K: G_f on the axis at r = mbar g; margin = min(R - r, r sin phi)."""
    P = load_design("s3q-prototype").platform
    s = feasible_sets(P, directions=800).force
    r, R, phi = P.mbar * P.gravity, 3 * 11.8, np.radians(32.0)
    expected = min(R - r, r * np.sin(phi))
    bm = block_margin(s, P.G()[:3])
    assert bm.lower - 1e-9 <= expected <= bm.upper + 1e-9
    outside = block_margin(s, np.array([0.0, 0.0, -(R + 2.0)]))  # 2 N beyond the cap
    assert outside.lower <= -2.0 + 1e-9 <= outside.upper + 1e-9 and outside.upper < 0


def test_planar_block_margin_off_the_plane():
    P = load_design("s2q-prototype").platform
    s = feasible_sets(P, directions=300).moment
    bm = block_margin(s, np.array([0.3, 0.0, 0.0]))  # 0.3 N m along the (flat) normal
    assert bm.off_hull == pytest.approx(0.3)
    assert bm.upper == pytest.approx(-0.3) and not bm.inside


def test_classify_matches_contains():
    P = load_design("s3q-prototype").platform
    G = P.G()
    Us = np.array([G, G * 3, G + [0, 0, 0, 1, 0, 0], G + [30, 0, 0, 0, 0, 0]])
    got = classify(P, Us)
    assert got.tolist() == [contains(P, u) for u in Us] == [True, False, True, False]
