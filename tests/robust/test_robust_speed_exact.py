"""The second round of robust-figure shortcuts (issue 19, speed) against brute force.

- the compiled membership pass (certificate, then the dual, one call) gives the allocator's verdict
  on every row it decides, and leaves undecided only rows the allocator hands to the SOCP;
- the arc points hold the arc of headings in their convex hull;
- the minimum lateral force with the golden-section phase on candidate vertices equals the plain
  search over every vertex and the per-vertex nominal figure;
- the pruned margin lower bound equals every alpha at every wrench; the blocked gap minima equal the
  single product.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import Delaunay

from smqtool.allocation.batch import allocate_batch
from smqtool.io import load_design
from smqtool.robust import figures as F
from smqtool.robust import lateral
from smqtool.robust.margin_bound import LOWER_ALPHAS, slack_bound
from smqtool.robust.membership import INSIDE, OUTSIDE, UNDECIDED, member_status, members, sector_slack
from smqtool.robust.uncertainty_file import parse_uncertainty
from smqtool.robust.vertices import degraded, hover_wrenches, vertices
from smqtool.wrenchset.figures import min_lateral
from smqtool.wrenchset.margin import MARGIN_SAMPLES, scaled_basis
from smqtool.wrenchset.rays import FastRayShooter
from smqtool.wrenchset.support import support

SET = {
    "name": "small",
    "payload": {"mass_kg": [0, 0.3], "com_m": {"min": [-0.02, -0.02, 0.0], "max": [0.02, 0.02, 0.0]}},
    "thrust_scale": [0.9, 1.0],
    "disturbance": {"force_N": [1, 1, 0], "torque_Nm": [0, 0, 0.1]},
}


@pytest.fixture(scope="module")
def square():
    p = load_design("s4q-square").platform
    u = parse_uncertainty(SET, "small")
    P = degraded(p, u)
    W, _, idx = F._distinct(hover_wrenches(P, vertices(u)), np.zeros(len(vertices(u))))
    return p, u, P, W, idx


def test_the_compiled_pass_is_the_allocators_verdict(square):
    _, _, P, W, _ = square
    rng = np.random.default_rng(11)
    for scale in (0.5, 3.0, 8.0):  # inside, near and beyond the boundary
        T = W + scale * rng.standard_normal(W.shape) * np.r_[1, 1, 1, 0.1, 0.1, 0.1]
        ref = allocate_batch(P, T)
        for cheap in (True, False):
            st = member_status(P, T, cheap=cheap)
            assert set(np.unique(st)) <= {INSIDE, OUTSIDE, UNDECIDED}
            assert not np.any((st == INSIDE) & ~ref.feasible)  # never accepts what the allocator refuses
            assert not np.any((st == OUTSIDE) & ref.feasible)
            np.testing.assert_array_equal(members(P, T, cheap=cheap), ref.feasible)
    # just inside the ray ends, where the dual hands over to the SOCP: undecided, and members() asks the SOCP
    shoot = FastRayShooter(P)
    ends = np.array([S + shoot.bracket(S, np.eye(6)[0]).value * (1 - 1e-9) * np.eye(6)[0] for S in W[:12]])
    st = member_status(P, ends)
    ref = allocate_batch(P, ends)
    assert np.any(st == UNDECIDED) and ref.solver == "dual+socp"
    assert not np.any((st == INSIDE) & ~ref.feasible) and not np.any((st == OUTSIDE) & ref.feasible)
    np.testing.assert_array_equal(members(P, ends), ref.feasible)


def test_grouped_batches_are_the_allocators_verdict(square):
    _, _, P, W, _ = square
    rng = np.random.default_rng(4)
    heads = rng.uniform(0, 2 * np.pi, 6)
    T = np.vstack([W + 19.0 * np.array([math.cos(h), math.sin(h), 0, 0, 0, 0]) for h in heads])
    groups = np.repeat(np.arange(heads.size), len(W))
    ref = allocate_batch(P, T).feasible
    assert 0 < ref.sum() < len(T)  # some rows in, some out
    for g in (groups, groups[::-1].copy(), None):
        st = member_status(P, T, groups=g)
        assert not np.any((st == INSIDE) & ~ref) and not np.any((st == OUTSIDE) & ref)
        np.testing.assert_array_equal(members(P, T, groups=g), ref)


def test_arc_points_hold_the_arc_in_their_hull():
    lo, hi, c = 0.3, 0.3 + 2 * math.radians(5), 7.0
    A = lateral.arc_points(lo, hi, c)[:, :2]
    hull = Delaunay(np.vstack([A, [[0.0, 0.0]]]))
    a = np.linspace(lo, hi, 2001)
    arc = c * np.c_[np.cos(a), np.sin(a)] * (1 - 1e-12)
    assert np.all(hull.find_simplex(arc) >= 0)
    beyond = c * np.c_[np.cos(a), np.sin(a)] * (1 + 1e-3)
    assert np.any(hull.find_simplex(beyond) < 0)  # and it is tight: not a much larger polygon


def _plain_search(shoot, W):
    """The nominal sampling and golden-section search on f(a) = min over every vertex's ray (no shortcut)."""

    def f(a):
        u = np.array([math.cos(a), math.sin(a), 0, 0, 0, 0])
        return max(min(shoot.bracket(S, u).value for S in W), 0.0)

    hs = np.linspace(0.0, 2 * np.pi, 72, endpoint=False)
    vals = np.array([f(a) for a in hs])
    k = int(np.argmin(vals))
    step = hs[1] - hs[0]
    lo, hi = hs[k] - step, hs[k] + step
    g = (math.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = f(x1), f(x2)
    while hi - lo > 1e-7:
        if f1 <= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = f(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = f(x2)
    return min(vals[k], f1, f2)


def test_the_minimum_lateral_force_on_candidates_is_the_plain_search(square, monkeypatch):
    p, u, P, W, idx = square
    shoot = FastRayShooter(P)
    used = []
    real = lateral._candidates
    monkeypatch.setattr(lateral, "_candidates", lambda *a: used.append(real(*a)) or used[-1])
    got, k = lateral.min_lateral(shoot, W, F._min_over_vertices)
    assert used and used[0] is not None and len(used[0]) < len(W)  # the shortcut ran, on fewer vertices
    want = _plain_search(shoot, W)
    assert got == pytest.approx(want, rel=1e-8)
    assert min_lateral(P, shoot, start=W[k])[0] == pytest.approx(got, rel=1e-6)  # the witness attains it
    monkeypatch.setattr(lateral, "MAX_CANDIDATES", 0)  # shortcut off: the search over every vertex
    off, _ = lateral.min_lateral(shoot, W, F._min_over_vertices)
    assert off == pytest.approx(got, rel=1e-8)
    fig = F.robust_capability(p, u).figures["max_lateral_force_N.min_over_directions"]
    assert fig.value == pytest.approx(got, rel=1e-9)


def _slack_bound_every_alpha(P, Lam, D, Q):
    """The bound before the pruning: every alpha at every wrench."""
    m, n = Lam.shape[0], P.n
    B = P.B
    N = np.linalg.svd(B)[2][P.actuation.rank :].T
    L0 = Lam.reshape(m, -1)
    Lc = (P.p * (0.5 * P.max_thrust)[:, None]).reshape(-1)
    move = (Lc[None, :] - L0) @ N @ N.T
    A = Q.T @ np.linalg.solve(D, B)
    best = np.zeros(m)
    for a in LOWER_ALPHAS:
        La = L0 + a * move
        rho = np.maximum(sector_slack(P, La.reshape(m, n, 3)), 0.0)
        M = A[None, :, :] * np.repeat(rho, 3, axis=1)[:, None, :]
        sig = np.linalg.svd(M, compute_uv=False)[:, -1]
        off = np.linalg.norm(np.linalg.solve(D, B @ (La - L0).T), axis=0)
        best = np.maximum(best, sig - off)
    return float(best.min())


def test_the_pruned_margin_bound_is_every_alpha_at_every_wrench(square):
    _, _, P, W, _ = square
    D, Q = scaled_basis(P)
    rng = np.random.default_rng(2)
    for scale in (0.0, 1.0, 3.0):
        T = W + scale * rng.standard_normal(W.shape) * np.r_[1, 1, 1, 0.05, 0.05, 0.05]
        a = allocate_batch(P, T)
        Lam = a.Lambda[a.feasible]
        assert slack_bound(P, Lam, D, Q) == pytest.approx(_slack_bound_every_alpha(P, Lam, D, Q), rel=1e-12)


def test_the_blocked_gap_minima_are_the_single_product(square):
    _, _, P, W, _ = square
    D, Q = scaled_basis(P)
    Y = np.random.default_rng(0).standard_normal((MARGIN_SAMPLES, Q.shape[1]))
    Wu = ((Y / np.linalg.norm(Y, axis=1, keepdims=True)) @ Q.T) @ np.linalg.inv(D)
    h = np.asarray(support(P, Wu), dtype=float)
    want = (h[:, None] - Wu @ W.T).min(axis=0)
    got = F._gap_minima(h, Wu, W)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(np.argsort(got)[: F.MARGIN_VERTICES], np.argsort(want)[: F.MARGIN_VERTICES])


def test_points_the_dual_leaves_undecided_are_settled_by_rays_exactly(square, monkeypatch):
    _, _, P, W, _ = square
    shoot = FastRayShooter(P)
    seen = []
    real = F.member_status
    monkeypatch.setattr(F, "member_status", lambda *a, **k: seen.append(real(*a, **k)) or seen[-1])
    for heading in (0.0, math.pi / 2, 1.1, 4.0):  # north and east: symmetric near-ties
        u = np.array([math.cos(heading), math.sin(heading), 0, 0, 0, 0])
        got, k = F._min_over_vertices(shoot, W, u)
        every = np.array([shoot.bracket(S, u).value for S in W])
        assert got == pytest.approx(every.min(), rel=1e-8)
        assert every[k] == pytest.approx(got, rel=1e-8)  # the witness attains it
    assert any(np.any(s == UNDECIDED) for s in seen)  # the ray path ran


def test_the_compiled_candidates_are_the_numpy_ones(square):
    from smqtool.allocation.kernels import membership as K
    from smqtool.robust import membership as M

    _, _, P, W, _ = square
    k = M._basis(P)
    n3 = 3 * P.n
    for T0 in (W.mean(axis=0), W[0] + np.r_[8.0, -3.0, 0, 0, 0, 0], W[3] + np.r_[0, 0, 0, 0.3, 0, 0.1]):
        want_b, want_M = M._candidates(k, T0)
        bases, Ms = np.zeros((2 * len(M.ALPHAS), n3)), np.zeros((2 * len(M.ALPHAS), n3, 6))
        c = K._candidates(np.ascontiguousarray(T0), k.rec, bases, Ms, np.empty(k.rec.width))
        assert c == len(want_b) > 1
        np.testing.assert_allclose(bases[:c], want_b, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(Ms[:c], want_M, rtol=1e-7, atol=1e-9)


def test_pruned_vertices_are_at_least_the_level_at_every_heading(square):
    _, _, P, W, _ = square
    shoot = FastRayShooter(P)
    c = F._min_over_vertices(shoot, W, np.array([1.0, 0, 0, 0, 0, 0]))[0] * (1 - 1e-9)
    keep = lateral._unpruned(P, W, c)
    pruned = np.setdiff1d(np.arange(len(W)), keep)
    assert 0 < pruned.size < len(W)
    for a in np.random.default_rng(8).uniform(0, 2 * np.pi, 16):
        u = np.array([math.cos(a), math.sin(a), 0, 0, 0, 0])
        t = np.array([shoot.bracket(W[v], u).value for v in pruned])
        assert np.all(t >= c * (1 - 1e-9))


def test_blocks_stop_at_their_first_row_not_inside_and_keep_the_verdict(square):
    _, _, P, W, _ = square
    K = 8
    h = 2 * np.pi * np.arange(K) / K
    A = np.zeros((K, 6))
    A[:, 0], A[:, 1] = np.cos(h), np.sin(h)
    rows = (W[:, None, :] + 18.0 * A[None, :, :]).reshape(-1, 6)  # some vertices all inside, some not
    g = np.tile(np.arange(K), len(W))
    full = member_status(P, rows, groups=g).reshape(len(W), K)
    blk = member_status(P, rows, groups=g, block=K).reshape(len(W), K)
    every_in = (full == INSIDE).all(axis=1)
    assert 0 < every_in.sum() < len(W)
    np.testing.assert_array_equal((blk == INSIDE).all(axis=1), every_in)
    for f, b in zip(full, blk, strict=True):  # the same verdicts up to the first row not inside, nothing after
        j = int(np.argmax(f != INSIDE)) if np.any(f != INSIDE) else K
        np.testing.assert_array_equal(b[: j + 1], f[: j + 1])
        assert np.all(b[j + 1 :] == UNDECIDED)
