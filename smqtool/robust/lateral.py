"""The robust minimum lateral force over headings: min over headings of min over vertices.

The search is the nominal one (:func:`smqtool.wrenchset.figures.golden_minimum`: 72 headings
sampled, then a golden-section search in the two sample steps around the best), each heading's
value ``f(a) = min_v t_v(a)``, ``t_v(a)`` the ray length from vertex v's hover wrench ``W_v`` along
the horizontal heading ``u(a)``. Two shortcuts keep its outcome:

* where the search only needs to know that a heading is no better than a value c it holds (a
  sample against the best sample so far; a golden-section point against the one it is compared
  with), every vertex's point ``W_v + c (1 - 1e-9) u(a)`` is tested at once
  (:func:`smqtool.robust.membership.member_status`; a point the dual leaves undecided, next to the
  boundary, by its vertex's ray): all inside proves ``f(a) >= c (1 - 1e-9)``;
* **vertices that cannot matter are left out of the sample tests.** After the first heading's exact
  value f(h_0), one membership batch proves, for most vertices, ``t_v(a) >= f(h_0) (1 - 1e-9)`` at
  every heading (:func:`_unpruned`: a regular polygon around W_v whose inscribed circle has that
  radius); every later sample test is at a value at most that, so it needs the other vertices only,
  and a sample's minimum over them, when at most that level, is its exact value;
* **the golden-section phase runs on a few candidate vertices.** After its first point x1, one
  membership batch proves that every other vertex has ``t_v(a) >= c`` on the whole bracket,
  ``c = max(f(best sample), f(x1))`` (every later test is at a value at most f(x1): the value the
  search keeps only falls): the arc ``{W_v + c u(a)}`` over the bracket lies in the convex hull of
  the points ``W_v + c u(a_i)`` (:data:`ARC_PIECES` + 1 headings a_i) and the tangents' crossings
  ``W_v + c / cos(delta / 2) u(mid_i)``, so these points in the (convex) feasible set prove it. The
  candidates are the best sample's vertex and the vertices this batch did not prove (at most
  :data:`MAX_CANDIDATES`, else no shortcut). Then, on the bracket, a test at a value at most c needs
  the candidates' points only (every other vertex is at least c), and the minimum over the
  candidates, when it is at most c, is ``f(a)``, exactly; elsewhere the plain evaluation over every
  vertex runs. The search takes the same steps as over every vertex.

Differences to the paper: none (the paper has no robust figures).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from smqtool.model.platform import Platform
from smqtool.robust.membership import INSIDE, OUTSIDE, UNDECIDED, member_status
from smqtool.wrenchset.figures import LATERAL_SAMPLES
from smqtool.wrenchset.rays import FastRayShooter

FloatArray = NDArray[np.float64]
#: ``(shoot, starts, u, first=, warm=) -> (min_v t_v, v)``: :func:`smqtool.robust.figures._min_over_vertices`.
MinOver = Callable[..., tuple[float, int]]

__all__ = ["ARC_PIECES", "MAX_CANDIDATES", "min_lateral"]

#: The golden-section ratio of :func:`smqtool.wrenchset.figures.golden_minimum`.
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
#: Sub-arcs of the golden-section bracket in the proof of the other vertices (2 ARC_PIECES + 1 points each).
ARC_PIECES = 4
#: Most candidate vertices whose rays stand for every vertex in the golden-section phase.
MAX_CANDIDATES = 48
_REL = 1.0 - 1e-9
#: Corners of the polygon that proves a vertex irrelevant to the heading samples (:func:`_unpruned`).
PRUNE_SIDES = 24


def _u(a: float) -> FloatArray:
    return np.array([math.cos(a), math.sin(a), 0.0, 0.0, 0.0, 0.0])


def arc_points(lo: float, hi: float, c: float, pieces: int = ARC_PIECES) -> FloatArray:
    """Horizontal force offsets (2 pieces + 1, 6) [N] whose convex hull holds the arc ``c u(a)``, a in [lo, hi]."""
    d = (hi - lo) / pieces
    a = lo + d * np.arange(pieces + 1)
    m = a[:-1] + d / 2
    r = np.r_[np.full(a.size, c), np.full(m.size, c / math.cos(d / 2))]
    h = np.r_[a, m]
    out = np.zeros((h.size, 6))
    out[:, 0], out[:, 1] = r * np.cos(h), r * np.sin(h)
    return out


def _candidates(
    shoot: FastRayShooter, W: FloatArray, k: int, lo: float, hi: float, c: float
) -> NDArray[np.intp] | None:
    """Vertex k and every vertex not proved ``t_v >= c`` on [lo, hi] by :func:`arc_points` (module docstring);
    None when there are more than :data:`MAX_CANDIDATES` or c is not positive."""
    if not (math.isfinite(c) and c > 0):
        return None
    others = np.flatnonzero(np.arange(len(W)) != k)
    A = arc_points(lo, hi, c)
    rows = (W[others][:, None, :] + A[None, :, :]).reshape(-1, 6)
    point = np.tile(np.arange(A.shape[0]), others.size)  # one base wrench per arc point
    st = member_status(shoot.platform, rows, groups=point, block=A.shape[0])  # a vertex's points: one block
    ok = (st == INSIDE).reshape(others.size, A.shape[0]).all(axis=1)  # undecided: a candidate
    bad = others[~ok]
    if bad.size + 1 > MAX_CANDIDATES:
        return None
    return np.r_[k, bad].astype(np.intp)


def _unpruned(P: Platform, W: FloatArray, c: float) -> NDArray[np.intp]:
    """The vertices (sorted indices into W) not proved ``t_v(a) >= c`` at every heading a.

    The regular :data:`PRUNE_SIDES`-gon of radius ``c / cos(pi / K)`` around W_v has the circle of radius c
    inside: its corners ``W_v + R u(2 pi i / K)`` in the (convex) feasible set prove every ray from W_v at
    least c long (one membership batch, one base wrench per corner heading; a vertex's corners after
    one that is not inside are not examined, and a corner the dual leaves undecided keeps the vertex).
    """
    K = PRUNE_SIDES
    h = 2 * np.pi * np.arange(K) / K
    A = np.zeros((K, 6))
    A[:, 0], A[:, 1] = np.cos(h), np.sin(h)
    rows = (W[:, None, :] + (c / math.cos(math.pi / K)) * A[None, :, :]).reshape(-1, 6)
    st = member_status(P, rows, groups=np.tile(np.arange(K), len(W)), block=K)  # a vertex's corners: one block
    ok = (st == INSIDE).reshape(len(W), K).all(axis=1)  # a corner left undecided keeps the vertex
    return np.flatnonzero(~ok)


class _Search:
    """The evaluations of the lateral search: f(a) and "no better than v" on tiers of vertices.

    A tier is ``(indices into W (sorted), level)``: every vertex outside it is proved at least ``level``
    wherever the tier is used; the tiers are tried smallest first, ``(every vertex, inf)`` last.
    """

    def __init__(self, shoot: FastRayShooter, W: FloatArray, min_over: MinOver) -> None:
        self.shoot, self.W, self.min_over = shoot, W, min_over
        self.every = np.arange(len(W))
        self.tiers: list[tuple[NDArray[np.intp], float]] = [(self.every, math.inf)]
        self.last = 0
        self.warm: list[FloatArray | None] = [None]

    def over(self, a: float, idx: NDArray[np.intp]) -> tuple[float, int]:
        """min over the vertices idx along heading a, from the last witness when it is among them."""
        pos = int(np.searchsorted(idx, self.last))
        first = pos if pos < idx.size and idx[pos] == self.last else 0
        t, k = self.min_over(self.shoot, self.W[idx], _u(a), first=first, warm=self.warm)
        self.last = int(idx[k])
        return max(t, 0.0), self.last

    def exact(self, a: float) -> tuple[float, int]:
        """f(a) and its witness: the minimum over the smallest tier whose minimum is at most its level."""
        for idx, level in self.tiers:
            t, k = self.over(a, idx)
            if t <= level or idx.size == len(self.W):
                return t, k
        return self.over(a, self.every)

    def no_better(self, a: float, v: float) -> bool:
        """Proves ``f(a) >= v (1 - 1e-9)`` (module docstring), on the smallest tier whose level is at least that."""
        idx = next((i for i, level in self.tiers if v * _REL <= level), self.every)
        S = self.W[idx]
        st = member_status(self.shoot.platform, S + (v * _REL) * _u(a)[None, :])
        if np.any(st == OUTSIDE):
            return False
        for j in np.flatnonzero(st == UNDECIDED):  # next to the boundary: its ray settles it
            br = self.shoot.bracket(S[j], _u(a), start=self.warm[0])
            if br.lo == -math.inf:
                return False
            self.warm[0] = br.normal
            if br.value < v * _REL:
                return False
        return True

    def point(self, a: float, fp: float) -> tuple[float, int]:
        """f at a, or (inf, -1) when known to be no better than the value fp > 0 it is compared with."""
        if fp > 0 and self.no_better(a, fp):
            return math.inf, -1
        return self.exact(a)


def min_lateral(
    shoot: FastRayShooter, W: FloatArray, min_over: MinOver, north: tuple[float, int, FloatArray | None] | None = None
) -> tuple[float, int]:
    """``(min over headings of min over vertices of t_v, witness index into W)`` (module docstring).

    Parameters
    ----------
    shoot : FastRayShooter
        On the degraded design.
    W : ndarray, shape (m, 6)
        The distinct hover wrenches of the vertices, F_O at x_c [N, N m]; every one feasible.
    min_over : callable
        The exact minimum over vertices along one direction
        (:func:`smqtool.robust.figures._min_over_vertices`).
    north : (float, int, ndarray or None), optional
        ``min_over`` along heading 0 already run (cold, from vertex 0): its value, witness and last normal;
        the search starts from them instead of running it again (the same computation).
    """
    s = _Search(shoot, W, min_over)
    hs = np.linspace(0.0, 2 * np.pi, LATERAL_SAMPLES, endpoint=False)
    vals = np.full(hs.size, math.inf)
    wit = np.zeros(hs.size, dtype=int)
    if north is None:
        vals[0], wit[0] = s.over(float(hs[0]), s.every)
    else:
        vals[0], wit[0], s.warm[0] = max(north[0], 0.0), north[1], north[2]
        s.last = north[1]
    if math.isfinite(vals[0]) and vals[0] > 0:  # every later sample test is at most at f(h_0) (1 - 1e-9)
        s.tiers.insert(0, (_unpruned(shoot.platform, W, float(vals[0]) * _REL), float(vals[0]) * _REL))
    for j in range(1, hs.size):
        best = float(vals.min())
        if not (math.isfinite(best) and best > 0 and s.no_better(float(hs[j]), best)):
            vals[j], wit[j] = s.exact(float(hs[j]))
    k = int(np.argmin(vals))
    step = float(hs[1] - hs[0])
    lo, hi = hs[k] - step, hs[k] + step
    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    f1, w1 = s.exact(x1)  # nothing to compare with
    # every later test is at a value <= f1 (the value kept only falls): the others proved above max(best sample, f1)
    c = max(float(vals[k]), f1)
    pool = next((i for i, level in s.tiers if c <= level and wit[k] in i), s.every)
    idx = _candidates(shoot, W[pool], int(np.searchsorted(pool, wit[k])), lo, hi, c)
    if idx is not None:
        s.tiers.insert(0, (np.sort(pool[idx]), c))
    f2, w2 = s.point(x2, f1)
    while hi - lo > 1e-7:
        if f1 <= f2:
            hi, x2, f2, w2 = x2, x1, f1, w1
            x1 = hi - _GOLDEN * (hi - lo)
            f1, w1 = s.point(x1, f2)
        else:
            lo, x1, f1, w1 = x1, x2, f2, w2
            x2 = lo + _GOLDEN * (hi - lo)
            f2, w2 = s.point(x2, f1)
    value, _, w = min((float(vals[k]), 0, int(wit[k])), (f1, 1, w1), (f2, 2, w2))
    return value, w
