"""Worst-case capability figures over an uncertainty set, each with its witness vertex.

Every figure of :mod:`smqtool.wrenchset.figures` is a ray length from a start wrench that is
affine in the parameters, in the feasible set of the degraded design
(:mod:`smqtool.robust.vertices`): its worst case is the minimum over the vertices, exactly.
The rays are the fast shooter's (:class:`~smqtool.wrenchset.rays.FastRayShooter`, with its
fall-back to the reference SOCP), one per vertex, warm-started along the vertex list. Per vertex:

* payload: start ``S_v`` = the vertex's hover wrench without its vertical weight, ray along
  ``-e3``: ``t_v / g - (k mbar + m)`` (the nominal definition when there is no uncertainty);
* horizontal force: start = the disturbance and payload moment only, the vertical force free;
* lateral forces and pure torques: rays from the vertex's hover wrench (null, with the reason,
  when some vertex cannot hover); the minimum lateral force over headings is the minimum over
  vertices of the minimum over 72 headings, refined by golden-section search at the worst vertex;
* hover margin: the smallest margin over the vertices (each a :class:`~smqtool.wrenchset.margin.Margin`,
  minus the projection distance for a vertex that cannot hover); the sampled support gaps of all
  vertices at once pick the vertices whose margins are refined.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import allocate_batch
from smqtool.model.platform import Platform
from smqtool.robust.lateral import min_lateral
from smqtool.robust.margin_bound import margin_lower_bound
from smqtool.robust.membership import INSIDE, OUTSIDE, UNDECIDED, member_status
from smqtool.robust.spec import Uncertainty
from smqtool.robust.uncertainty_file import check_against
from smqtool.robust.vertices import DISTURBANCE_ONLY, Vertex, degraded, hover_wrenches, hull_rows, vertices
from smqtool.wrenchset.figures import AXES
from smqtool.wrenchset.margin import MARGIN_SAMPLES, scaled_basis, wrench_margin_bracket
from smqtool.wrenchset.rays import FastRayShooter
from smqtool.wrenchset.support import support, support_point

FloatArray = NDArray[np.float64]

__all__ = ["RobustCapability", "RobustFigure", "robust_capability"]

_E3 = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
_UP = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
#: Vertices whose hover margin is refined (those with the smallest sampled gaps).
MARGIN_VERTICES = 4
#: OpenBLAS runs a product of m n k at least this on every thread (SMP_THRESHOLD_MIN x GEMM_MULTITHREAD_THRESHOLD).
BLAS_THREADED_MNK = 262_144
#: Rays per round at the vertices a membership test failed (the smallest upper bounds first).
RAYS_PER_ROUND = 4


@dataclass(frozen=True)
class RobustFigure:
    """A worst-case figure: its value, the vertex that attains it, or why it does not exist."""

    value: float | None
    witness: Vertex | None
    reason: str = ""


@dataclass(frozen=True)
class RobustCapability:
    """Every robust figure of a design (module docstring).

    Attributes
    ----------
    uncertainty : Uncertainty
    degraded : Platform
        The design at its lowest thrust and joint-range corner.
    n_vertices : int
    hover_feasible : bool
        Every vertex's hover wrench is feasible.
    figures : dict of str to RobustFigure
        Keyed by the dotted ``check-design --json`` names (``max_payload_kg``,
        ``max_lateral_force_N.north``, ``max_torque_Nm.yaw``, ``hover_margin`` ...).
    hover_margin_lower_bound : float
        Certified lower bound of the robust hover margin [N] (the margin is a bracket, as nominally).
    """

    uncertainty: Uncertainty
    degraded: Platform
    n_vertices: int
    hover_feasible: bool
    figures: dict[str, RobustFigure]
    hover_margin_lower_bound: float

    def to_dict(self) -> dict[str, Any]:
        """The ``robust`` object of ``check-design --json``: the nominal keys, plus ``witness`` and reasons."""
        f = self.figures

        def v(key: str) -> float | None:
            return f[key].value

        return {
            "uncertainty": self.uncertainty.name,
            "uncertainty_file": self.uncertainty.source,
            "vertices": self.n_vertices,
            "hover_feasible": self.hover_feasible,
            "hover_margin": v("hover_margin"),
            "hover_margin_lower_bound": self.hover_margin_lower_bound,
            "max_payload_kg": v("max_payload_kg"),
            "max_lateral_force_N": {k: v(f"max_lateral_force_N.{k}") for k in ("north", "east", "min_over_directions")},
            "max_horizontal_force_N": v("max_horizontal_force_N"),
            "max_torque_Nm": {ax: v(f"max_torque_Nm.{ax}") for ax in AXES},
            "witness": {k: None if r.witness is None else r.witness.to_dict() for k, r in f.items()},
            "unavailable": {k: r.reason for k, r in f.items() if r.value is None},
        }


def _min_rays(
    shoot: FastRayShooter, starts: FloatArray, u: FloatArray, post: Callable[[float, int], float] | None = None
) -> tuple[float, int]:
    """``min_v t_v`` (after ``post(t_v, v)``) over the starts (m, 6) along u by one ray each (-inf: a start fails).

    For shooters with free directions (the horizontal force), where a membership test would need them too.
    """
    best, arg, w = math.inf, 0, None
    for k, S in enumerate(starts):
        br = shoot.bracket(S, u, start=w)
        w = br.normal if math.isfinite(br.lo) else None
        t = br.value
        t = post(t, k) if post is not None and t != -math.inf else t
        if t < best:
            best, arg = t, k
    return best, arg


def _min_over_vertices(
    shoot: FastRayShooter,
    starts: FloatArray,
    u: FloatArray,
    offset: FloatArray | None = None,
    first: int = 0,
    warm: list[FloatArray | None] | None = None,
) -> tuple[float, int]:
    """``min_v (t_v - c_v)`` over the starts (m, 6) along u, by few rays and batched membership tests.

    Shoot the ray of one vertex (value ``b = t_k - c_k``); then every other vertex's point
    ``S_v + (b + c_v)(1 - 1e-9) u`` is tested at once (:func:`smqtool.robust.membership.member_status`:
    a cheap certificate, then the dual; a point the dual leaves undecided, next to the boundary, is
    settled by its vertex's ray, which then counts as shot, its value a new b only where the point is
    outside, as the SOCP's verdict would have it): if all are feasible, every
    ``t_v >= (b + c_v)(1 - 1e-9)`` and b is the minimum (to 1e-9 relative, as the rays themselves);
    otherwise the next rays go to failing vertices (up to :data:`RAYS_PER_ROUND`, the smallest
    upper bounds from the normals so far first: closed-form support function), which lowers b. A vertex
    whose upper bound is already below b gets its ray before any test. The vertices already shot are
    not tested again; the caller passes distinct starts (:func:`_distinct`). ``warm`` holds a normal to
    warm-start the first ray from (a nearby direction's), and gets the last one. Returns ``(b, k)``;
    ``(-inf, k)`` when a start is infeasible. Exact, and few rays and batches instead of one ray per vertex.
    """
    P = shoot.platform
    c = np.zeros(len(starts)) if offset is None else offset
    best, arg, w = math.inf, first, (warm[0] if warm else None)
    open_ = np.ones(len(starts), dtype=bool)
    ub = np.full(len(starts), math.inf)  # certified upper bounds of t_v - c_v
    queue = [first]
    while True:
        for k in queue:
            br = shoot.bracket(starts[k], u, start=w)
            if br.lo == -math.inf:
                return -math.inf, k
            w = br.normal
            if warm is not None:
                warm[0] = w
            open_[k] = False
            if br.value - c[k] < best:
                best, arg = br.value - c[k], k
            ub = np.minimum(ub, (float(support(P, w)) - starts @ w) - c)  # w.u = 1
        rest = np.flatnonzero(open_)
        if rest.size == 0:
            return best, arg
        below = rest[ub[rest] < best]
        if below.size:  # certainly below the best so far: their rays first, no membership test yet
            queue = [int(j) for j in below[np.argsort(ub[below])][:RAYS_PER_ROUND]]
            continue
        need = (best + c[rest]) * (1.0 - 1e-9)
        st = member_status(P, starts[rest] + need[:, None] * u[None, :])
        was, pending = best, []
        for j, t_need in zip(rest[st == UNDECIDED], need[st == UNDECIDED], strict=True):
            br = shoot.bracket(starts[j], u, start=w)  # settles the point (cheaper than the SOCP)
            if br.lo == -math.inf:
                return -math.inf, int(j)
            w = br.normal
            if warm is not None:
                warm[0] = w
            open_[j] = False
            pending.append(w)
            if br.value < t_need and br.value - c[j] < best:  # outside: its ray is a new best
                best, arg = br.value - c[j], int(j)
        bad = rest[st == OUTSIDE]
        if bad.size == 0 and best == was:
            return best, arg
        for wp in pending:  # the settling rays' bounds, needed only now
            ub = np.minimum(ub, (float(support(P, wp)) - starts @ wp) - c)
        pending.clear()
        queue = [int(j) for j in bad[np.argsort(ub[bad])][:RAYS_PER_ROUND]]


def _min_free_rays(shoot: FastRayShooter, starts: FloatArray, u: FloatArray) -> tuple[float, int]:
    """``min_v max(t_v, 0)`` along u with the shooter's free vertical force, by few rays and membership tests.

    After a ray at vertex k (value t_k, supporting normal w with w.e3 = 0), the support point of the set
    along w gives a vertical force z* of a point where the ray ends; every other vertex's point
    ``S_v + b (1 - 1e-9) u + z* e3`` (b the smallest value so far) in the set proves ``t_v >= b (1 - 1e-9)``
    (a sufficient test: some z works). Every normal so far bounds every ray from above,
    ``t_v <= h(w) - w.S_v``: a vertex whose bound is below b gets its ray before any test (the smallest
    bound first), and otherwise the vertices not proved get rays, the smallest bound first. A point the
    dual leaves undecided (next to the boundary) is settled by its vertex's ray, whose value then counts
    only below the level it was tested at (above it, the point was inside); after a test that proved
    nothing, :data:`RAYS_PER_ROUND` rays run before the next (near-tied vertices: each needs its ray). At
    worst one ray per vertex, as before; exact either way.
    """
    P = shoot.platform
    best, arg, k, w = math.inf, 0, 0, None
    open_ = np.ones(len(starts), dtype=bool)
    ub = np.full(len(starts), math.inf)  # certified upper bounds of t_v
    level = np.full(len(starts), math.inf)  # a level at which the dual left the vertex's point undecided
    zs: list[float] = []  # vertical force of the support point along each normal (computed when a test needs it)
    normals: list[FloatArray] = []
    shot: list[int] = []
    idle = 0  # rays since a test that proved nothing (0: test after the next ray)
    for _ in range(len(starts)):
        br = shoot.bracket(starts[k], u, start=w)
        open_[k] = False
        t = br.value
        if t == -math.inf:
            return -math.inf, k
        if max(t, 0.0) < best and not t >= level[k]:  # t >= level: the point was next to the boundary, inside
            best, arg = max(t, 0.0), k
            idle = 0
        if math.isfinite(br.lo):
            w = br.normal
            normals.append(w)
            shot.append(k)
            ub = np.minimum(ub, float(support(P, w)) - starts @ w)
        rest = np.flatnonzero(open_)
        if rest.size == 0:
            break
        below = rest[ub[rest] < best]
        if below.size:  # certainly below the best so far: its ray first, no membership test
            k = int(below[int(np.argmin(ub[below]))])
            continue
        if shot and idle == 0:  # each row with the vertical force of the nearest vertex shot so far
            if len(zs) < len(normals):  # the support points of the normals since the last test, at once
                zs.extend(float(z) for z in support_point(P, np.asarray(normals[len(zs) :]))[:, 2])
            d = ((starts[rest][:, None, :] - starts[shot][None, :, :]) ** 2).sum(axis=2)
            test = starts[rest] + best * (1.0 - 1e-9) * u[None, :]
            test[:, 2] += np.asarray(zs)[np.argmin(d, axis=1)]
            st = member_status(P, test, cheap=False)  # points near the boundary: the dual's verdict
            und = rest[st == UNDECIDED]  # next to the boundary: their rays settle them
            level[und] = np.minimum(level[und], best * (1.0 - 1e-9))
            idle = RAYS_PER_ROUND if np.all(st != INSIDE) else 0  # nothing proved: a few rays before the next test
            rest = rest[st != INSIDE]
            if rest.size == 0:
                return best, arg
        idle = max(idle - 1, 0)
        k = int(rest[int(np.argmin(ub[rest]))])
        open_[:] = False
        open_[rest] = True
    return best, arg


def _distinct(starts: FloatArray, offset: FloatArray) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
    """Equal starts kept once, with their largest offset: ``min_v (t_v - c_v)`` is unchanged (t_v depends on
    S_v alone); then only the vertices of the hull of the points ``(S_v, c_v)``
    (:func:`smqtool.robust.vertices.hull_rows`): ``t_v - c_v`` is concave in them, so its minimum is at one.
    Returns the kept starts, their offsets and the index of the vertex each stands for."""
    order = np.argsort(-offset, kind="stable")
    _, first = np.unique(starts[order], axis=0, return_index=True)
    keep = np.sort(order[first])
    X = np.column_stack([starts[keep], offset[keep]])
    rest = tuple(j for j in range(X.shape[1]) if j not in DISTURBANCE_ONLY)
    keep = keep[hull_rows(X, (DISTURBANCE_ONLY, rest))]
    return starts[keep], offset[keep], keep


def _figure(value: float, k: int, verts: list[Vertex], missing: str) -> RobustFigure:
    if value == -math.inf:
        return RobustFigure(None, verts[k], missing)
    return RobustFigure(float(value), verts[k])


def _hover_margin(
    P: Platform, W: FloatArray, feasible: np.ndarray, Lam: FloatArray, shoot: FastRayShooter
) -> tuple[float, float, int]:
    """Smallest margin over the vertices as a bracket ``(value, certified lower bound, vertex)``.

    Every vertex's margin is at most its smallest sampled support gap; the vertex with the smallest
    sampled gap gets the full bracket of :func:`wrench_margin_bracket`, and each of the next
    ``MARGIN_VERTICES - 1`` gets it too when one ray from it along the first one's nearest direction
    (an upper bound of its margin) comes out below the value so far. The lower bound is
    :func:`~smqtool.robust.margin_bound.margin_lower_bound` over every vertex. Where some vertex cannot
    hover: minus the largest projection distance (exact).
    """
    if not feasible.all():  # the farthest infeasible vertex: minus its projection distance
        ms = [(wrench_margin_bracket(P, W[k], None).value, int(k)) for k in np.flatnonzero(~feasible)]
        m, k = min(ms)
        return m, m, k
    D, Q = scaled_basis(P)
    Y = np.random.default_rng(0).standard_normal((MARGIN_SAMPLES, Q.shape[1]))
    Wu = ((Y / np.linalg.norm(Y, axis=1, keepdims=True)) @ Q.T) @ np.linalg.inv(D)
    order = np.argsort(_gap_minima(np.asarray(support(P, Wu), dtype=float), Wu, W))[:MARGIN_VERTICES]
    first = wrench_margin_bracket(P, W[order[0]], Lam[order[0]], shooter=shoot)
    m, k = first.value, int(order[0])
    for j in order[1:]:
        if shoot(W[j], D @ first.direction) < m:  # the ray is an upper bound of vertex j's margin
            mj = wrench_margin_bracket(P, W[j], Lam[j], shooter=shoot).value
            m, k = min((m, k), (mj, int(j)))
    return m, min(margin_lower_bound(P, Lam, D, Q), m), k


def _gap_minima(h: FloatArray, Wu: FloatArray, W: FloatArray) -> FloatArray:
    """``min_s (h_s - Wu_s . W_v)`` per vertex v (m,): sampled support gaps, support values h (s,) along Wu (s, 6).

    In blocks of vertices: one (s, 6) x (6, m) product is large enough for OpenBLAS to run it on every
    thread, whose threads then spin and cost CPU time (on s4q-square under field-conditions the hover
    margin took 68 ms of CPU time in one product, 26 ms in blocks); each block's product stays below
    OpenBLAS's threading threshold (:data:`BLAS_THREADED_MNK`).
    """
    out = np.empty(W.shape[0])
    blk = max(1, (BLAS_THREADED_MNK - 1) // (Wu.shape[0] * Wu.shape[1]))
    for j in range(0, W.shape[0], blk):
        out[j : j + blk] = (h[:, None] - Wu @ W[j : j + blk].T).min(axis=0)
    return out


def robust_capability(platform: Platform, u: Uncertainty) -> RobustCapability:
    """The worst case of every capability figure over the uncertainty set (module docstring).

    Raises
    ------
    DesignError
        The uncertainty file does not fit the design (quadrotor names, ranges, fault count).
    SolverError
        A ray or projection the reference SOCP could not decide either.
    """
    check_against(u, platform)
    P = degraded(platform, u)
    verts = vertices(u)
    W_all = hover_wrenches(P, verts)
    g, mbar = P.gravity, P.mbar
    shoot, side = FastRayShooter(P), FastRayShooter(P, free=_E3)
    weight = np.array([(v.mass_scale * mbar + v.payload_kg) * g for v in verts])
    lift = W_all.copy()
    lift[:, 2] += weight  # the hover wrench without its vertical weight
    figs: dict[str, RobustFigure] = {}
    L, cL, iL = _distinct(lift, weight)
    t, k = _min_over_vertices(shoot, L, _UP, offset=cL, first=int(np.argmax(cL)))
    t = t / g if t != -math.inf else t
    figs["max_payload_kg"] = _figure(
        t, int(iL[k]), verts, "some vertex's moment or disturbance cannot be held at any lift"
    )
    flat = lift.copy()
    flat[:, 2] = 0.0
    F, _, iF = _distinct(flat, np.zeros(len(flat)))
    t, k = _min_free_rays(side, F, np.array([1.0, 0, 0, 0, 0, 0]))
    figs["max_horizontal_force_N"] = _figure(t, int(iF[k]), verts, "some vertex's moment or disturbance cannot be held")
    W, _, iW = _distinct(W_all, np.zeros(len(W_all)))
    vw = [verts[i] for i in iW]
    batch = allocate_batch(P, W)
    hover = bool(batch.feasible.all())
    _hovering(P, W, vw, hover, batch.feasible, shoot, figs)
    m, lower, k = _hover_margin(P, W, batch.feasible, batch.Lambda, shoot)
    figs["hover_margin"] = RobustFigure(float(m), vw[k])
    return RobustCapability(u, P, len(verts), hover, figs, float(lower))


def _hovering(
    P: Platform, W: FloatArray, verts: list[Vertex], hover: bool, feasible: np.ndarray, shoot: FastRayShooter,
    figs: dict[str, RobustFigure],
) -> None:  # fmt: skip
    """The figures that need every vertex to hover: lateral forces and pure torques (module docstring)."""
    keys = [f"max_lateral_force_N.{k}" for k in ("north", "east", "min_over_directions")]
    keys += [f"max_torque_Nm.{ax}" for ax in AXES]
    if not hover:
        k = int(np.flatnonzero(~feasible)[0])
        for key in keys:
            figs[key] = RobustFigure(None, verts[k], "cannot hover at some vertex of the uncertainty set")
        return
    north: tuple[float, int, FloatArray | None] = (math.inf, 0, None)
    for key, a in (("north", 0.0), ("east", math.pi / 2)):
        warm: list[FloatArray | None] = [None]
        t, k = _min_over_vertices(shoot, W, np.array([math.cos(a), math.sin(a), 0, 0, 0, 0]), warm=warm)
        figs[f"max_lateral_force_N.{key}"] = RobustFigure(max(t, 0.0), verts[k])
        north = (t, k, warm[0]) if key == "north" else north
    for j, ax in enumerate(AXES):
        e = np.eye(6)[3 + j]
        tn, kn = _min_over_vertices(shoot, W, -e)
        tp, kp = _min_over_vertices(shoot, W, e)
        figs[f"max_torque_Nm.{ax}"] = RobustFigure(max(min(tn, tp), 0.0), verts[kn if tn <= tp else kp])
    t, k = min_lateral(shoot, W, _min_over_vertices, north=north)  # heading 0 is north: computed once
    figs["max_lateral_force_N.min_over_directions"] = RobustFigure(t, verts[k])
