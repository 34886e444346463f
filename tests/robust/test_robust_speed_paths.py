"""The fast paths of the robust figures against brute force: membership certificate, pruned minima, margin bound.

Each fast path must give what the plain computation gives (one ray per vertex, one allocation per
row): the cheap membership certificate never accepts a row the allocator refuses; the pruned
minimum over vertices equals the minimum of every vertex's own ray; the lower bound of the robust
hover margin holds (random points that close to a vertex's hover wrench are all feasible) and is
never below the per-vertex bound it replaces.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from smqtool.allocation.batch import allocate_batch
from smqtool.io import load_design
from smqtool.robust import figures as F
from smqtool.robust.margin_bound import margin_lower_bound
from smqtool.robust.membership import _cheap, members
from smqtool.robust.uncertainty_file import load_uncertainty
from smqtool.robust.vertices import degraded, hover_wrenches, vertices
from smqtool.wrenchset.margin import lower_bound, scaled_basis
from smqtool.wrenchset.rays import FastRayShooter

E3 = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])


@pytest.fixture(scope="module")
def field():
    p = load_design("s4q-square").platform
    u = load_uncertainty("field-conditions")
    P = degraded(p, u)
    W, _, idx = F._distinct(hover_wrenches(P, vertices(u)), np.zeros(len(vertices(u))))
    return P, W


def test_the_cheap_certificate_never_accepts_what_the_allocator_refuses(field):
    P, W = field
    rng = np.random.default_rng(3)
    for scale in (0.5, 2.0, 6.0):  # hover wrenches pushed sideways: inside, near and beyond the boundary
        T = W + scale * rng.standard_normal(W.shape) * np.r_[1, 1, 1, 0.1, 0.1, 0.1]
        cheap = _cheap(P, T)
        truth = np.asarray(allocate_batch(P, T).feasible, dtype=bool)
        assert not np.any(cheap & ~truth)
        np.testing.assert_array_equal(members(P, T), truth)  # and the combined test is the allocator's
    assert _cheap(P, W).mean() > 0.9  # it does the work where the rows are well inside


def _brute(shoot, starts, u, offset=None):
    c = np.zeros(len(starts)) if offset is None else offset
    t = np.array([shoot.bracket(S, u).value for S in starts]) - c
    return float(t.min())


@pytest.mark.parametrize("heading", [0.0, 0.7, 2.0])
def test_the_pruned_minimum_over_vertices_is_the_minimum_of_every_ray(field, heading):
    P, W = field
    shoot = FastRayShooter(P)
    u = np.array([math.cos(heading), math.sin(heading), 0, 0, 0, 0])
    got, k = F._min_over_vertices(shoot, W, u)
    assert got == pytest.approx(_brute(shoot, W, u), rel=1e-8)
    assert shoot.bracket(W[k], u).value == pytest.approx(got, rel=1e-9)  # the witness attains it


def test_the_pruned_horizontal_force_is_the_minimum_of_every_ray(field):
    P, W = field
    side = FastRayShooter(P, free=E3)
    flat = W.copy()
    flat[:, 2] = 0.0
    flat, _, _ = F._distinct(flat, np.zeros(len(flat)))
    got, k = F._min_free_rays(side, flat, np.array([1.0, 0, 0, 0, 0, 0]))
    want = min(max(side.bracket(S, np.array([1.0, 0, 0, 0, 0, 0])).value, 0.0) for S in flat)
    assert got == pytest.approx(want, rel=1e-8)


@pytest.mark.parametrize("name", ["s4q-square", "s6q-hexagon"])
def test_the_margin_lower_bound_holds_and_is_no_looser_than_the_per_vertex_one(name):
    p = load_design(name).platform
    u = load_uncertainty("field-conditions")
    P = degraded(p, u)
    W, _, _ = F._distinct(hover_wrenches(P, vertices(u)), np.zeros(len(vertices(u))))
    a = allocate_batch(P, W)
    D, Q = scaled_basis(P)
    r = F.robust_capability(p, u)
    lb = r.hover_margin_lower_bound
    old = min(lower_bound(P, a.Lambda[j], D, Q) for j in range(len(W)))  # the per-vertex bound it replaces
    assert old * (1 - 1e-12) <= lb <= r.figures["hover_margin"].value and lb > 0
    assert margin_lower_bound(P, a.Lambda, D, Q) == pytest.approx(lb, rel=1e-12)
    # independent: random points at that distance (scaled metric) from random vertices are all feasible
    rng = np.random.default_rng(5)
    Y = rng.standard_normal((4000, 6))
    Y /= np.linalg.norm(Y, axis=1, keepdims=True)
    pick = rng.integers(0, len(W), 4000)
    pts = W[pick] + (lb * (1 - 1e-9)) * Y @ D.T
    assert np.all(allocate_batch(P, pts).feasible)


def test_the_lazy_minimum_lateral_force_is_the_minimum_over_vertices_of_the_nominal_one():
    from smqtool.robust.uncertainty_file import parse_uncertainty
    from smqtool.wrenchset.figures import min_lateral

    p = load_design("s6q-hexagon").platform
    u = parse_uncertainty({"name": "b", "disturbance": {"force_N": [1.0, 0.5, 0.0], "torque_Nm": [0, 0, 0.1]}}, "b")
    r = F.robust_capability(p, u)
    shoot = FastRayShooter(p)
    each = [min_lateral(p, shoot, start=W)[0] for W in hover_wrenches(p, vertices(u))]  # per vertex, nominally
    got = r.figures["max_lateral_force_N.min_over_directions"]
    assert got.value == pytest.approx(min(each), rel=1e-6)
    assert min_lateral(p, shoot, start=hover_wrenches(p, [got.witness])[0])[0] == pytest.approx(got.value, rel=1e-6)
