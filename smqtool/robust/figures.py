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
from smqtool.robust.spec import Uncertainty
from smqtool.robust.uncertainty_file import check_against
from smqtool.robust.vertices import Vertex, degraded, hover_wrenches, vertices
from smqtool.wrenchset.figures import AXES, LATERAL_SAMPLES, golden_minimum
from smqtool.wrenchset.margin import MARGIN_SAMPLES, lower_bound, scaled_basis, wrench_margin_bracket
from smqtool.wrenchset.rays import FastRayShooter
from smqtool.wrenchset.support import support

FloatArray = NDArray[np.float64]

__all__ = ["RobustCapability", "RobustFigure", "robust_capability"]

_E3 = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
_UP = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
#: Vertices whose hover margin is refined (those with the smallest sampled gaps).
MARGIN_VERTICES = 4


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
    shoot: FastRayShooter, starts: FloatArray, u: FloatArray, offset: FloatArray | None = None, first: int = 0
) -> tuple[float, int]:
    """``min_v (t_v - c_v)`` over the starts (m, 6) along u, by few rays and batched membership tests.

    Shoot the ray of one vertex (value ``b = t_k - c_k``); then every vertex's point
    ``S_v + (b + c_v)(1 - 1e-9) u`` is tested with the fast batch allocator: if all are feasible, every
    ``t_v >= (b + c_v)(1 - 1e-9)`` and b is the minimum (to 1e-9 relative, as the rays themselves);
    otherwise the next ray is the failing vertex with the smallest upper bound from the last normal
    (closed-form support function), which lowers b. Returns ``(b, k)``; ``(-inf, k)`` when a start
    is infeasible. Exact, and one ray plus one batch instead of one ray per vertex.
    """
    P = shoot.platform
    c = np.zeros(len(starts)) if offset is None else offset
    best, arg, k, w = math.inf, first, first, None
    for _ in range(len(starts)):
        br = shoot.bracket(starts[k], u, start=w)
        if br.lo == -math.inf:
            return -math.inf, k
        w = br.normal
        if br.value - c[k] < best:
            best, arg = br.value - c[k], k
        test = starts + ((best + c) * (1.0 - 1e-9))[:, None] * u[None, :]
        bad = np.flatnonzero(~allocate_batch(P, test).feasible)
        if bad.size == 0:
            return best, arg
        ub = (float(support(P, w)) - starts[bad] @ w) - c[bad]  # w.u = 1: upper bounds of t_v - c_v
        k = int(bad[int(np.argmin(ub))])
    return best, arg


def _figure(value: float, k: int, verts: list[Vertex], missing: str) -> RobustFigure:
    if value == -math.inf:
        return RobustFigure(None, verts[k], missing)
    return RobustFigure(float(value), verts[k])


def _hover_margin(
    P: Platform, W: FloatArray, feasible: np.ndarray, Lam: FloatArray, shoot: FastRayShooter
) -> tuple[float, float, int]:
    """Smallest margin over the vertices as a bracket ``(value, certified lower bound, vertex)``.

    Every vertex's margin is at most its smallest sampled support gap and at least the certified
    bound of its allocation (:func:`smqtool.wrenchset.margin.lower_bound`); the vertices with the
    smallest sampled gaps get the full bracket of :func:`wrench_margin_bracket`. Where some vertex
    cannot hover: minus the largest projection distance (exact).
    """
    if not feasible.all():  # the farthest infeasible vertex: minus its projection distance
        ms = [(wrench_margin_bracket(P, W[k], None).value, int(k)) for k in np.flatnonzero(~feasible)]
        m, k = min(ms)
        return m, m, k
    D, Q = scaled_basis(P)
    Y = np.random.default_rng(0).standard_normal((MARGIN_SAMPLES, Q.shape[1]))
    Wu = ((Y / np.linalg.norm(Y, axis=1, keepdims=True)) @ Q.T) @ np.linalg.inv(D)
    gaps = np.asarray(support(P, Wu), dtype=float)[:, None] - Wu @ W.T  # (samples, vertices)
    order = np.argsort(gaps.min(axis=0))[:MARGIN_VERTICES]
    ms = [(wrench_margin_bracket(P, W[k], Lam[k], shooter=shoot).value, int(k)) for k in order]
    m, k = min(ms)
    lower = min(min(lower_bound(P, Lam[j], D, Q) for j in range(len(W))), m)
    return m, lower, k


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
    W = hover_wrenches(P, verts)
    g, mbar = P.gravity, P.mbar
    shoot, side = FastRayShooter(P), FastRayShooter(P, free=_E3)
    weight = np.array([(v.mass_scale * mbar + v.payload_kg) * g for v in verts])
    lift = W.copy()
    lift[:, 2] += weight  # the hover wrench without its vertical weight
    figs: dict[str, RobustFigure] = {}
    t, k = _min_over_vertices(shoot, lift, _UP, offset=weight, first=int(np.argmax(weight)))
    t = t / g if t != -math.inf else t
    figs["max_payload_kg"] = _figure(t, k, verts, "some vertex's moment or disturbance cannot be held at any lift")
    flat = lift.copy()
    flat[:, 2] = 0.0
    t, k = _min_rays(side, flat, np.array([1.0, 0, 0, 0, 0, 0]), post=lambda t, j: max(t, 0.0))
    figs["max_horizontal_force_N"] = _figure(t, k, verts, "some vertex's moment or disturbance cannot be held")
    batch = allocate_batch(P, W)
    hover = bool(batch.feasible.all())
    _hovering(P, W, verts, hover, batch.feasible, shoot, figs)
    m, lower, k = _hover_margin(P, W, batch.feasible, batch.Lambda, shoot)
    figs["hover_margin"] = RobustFigure(float(m), verts[k])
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
    for key, a in (("north", 0.0), ("east", math.pi / 2)):
        t, k = _min_over_vertices(shoot, W, np.array([math.cos(a), math.sin(a), 0, 0, 0, 0]))
        figs[f"max_lateral_force_N.{key}"] = RobustFigure(max(t, 0.0), verts[k])
    for j, ax in enumerate(AXES):
        e = np.eye(6)[3 + j]
        tn, kn = _min_over_vertices(shoot, W, -e)
        tp, kp = _min_over_vertices(shoot, W, e)
        figs[f"max_torque_Nm.{ax}"] = RobustFigure(max(min(tn, tp), 0.0), verts[kn if tn <= tp else kp])
    figs["max_lateral_force_N.min_over_directions"] = _min_lateral(shoot, W, verts)


def _min_lateral(shoot: FastRayShooter, W: FloatArray, verts: list[Vertex]) -> RobustFigure:
    """min over headings of min over vertices: the nominal sampling and golden-section search of
    :func:`smqtool.wrenchset.figures.min_lateral`, each heading's value the minimum over vertices."""
    last = [0]

    def f(a: float) -> float:
        t, k = _min_over_vertices(shoot, W, np.array([math.cos(a), math.sin(a), 0, 0, 0, 0]), first=last[0])
        last[0] = k
        return max(t, 0.0)

    value, heading = golden_minimum(f, LATERAL_SAMPLES)
    f(heading)
    return RobustFigure(value, verts[last[0]])
