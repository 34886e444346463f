"""Why the worst case over an uncertainty box is at a vertex, and the vertices themselves.

At level attitude every figure of ``check-design`` asks whether wrenches ``S(p) + t u`` lie in
the feasible set U of the (degraded) design, with wrenches about the design's nominal CoM x_c
in F_O. The parameters enter as follows:

* **thrust and joint-range degradation** shrink every sector K_i, so U shrinks (nested sets):
  the worst case is the lowest corner, ``lambda_bar_i * thrust_scale_lo`` and
  ``phi_i + delta_lo``, applied to the design once (:func:`degraded`);
* **the platform's mass scale k, a payload of mass m at r, a disturbance wrench (f, tau)** enter
  the wrench affinely, through ``(k, m, m r, f, tau)``: hovering needs
  ``U = [-(k mbar + m) g e3 - f; -m g (r - x_c) x e3 - tau]`` (the payload's weight acts at r,
  the disturbance adds to the external wrench F_e of Eq. (4)). The set of ``(m, m r)`` with
  m in [m_lo, m_hi] and r in a box is the convex hull of ``(m_lo, m_lo r_v)`` and
  ``(m_hi, m_hi r_v)`` over the box's corners r_v, so the parameter set's image is the convex
  hull of the product of these vertex sets.

A ray length ``t(p) = max {t : S(p) + t u in U}`` of a convex U with S affine in p is concave
in p (the set of feasible (p, t) is convex), so its minimum over a polytope of parameters is
attained at a vertex; so is a hover verdict (U convex). The robust figures are therefore the
minimum over the vertices, **exactly**, with the minimising vertex as the witness. Difference to
a design file with the witness applied: the pushes and the extra payload of the figures act at
the nominal CoM x_c, not at the CoM shifted by the uncertain payload (about a moving point the
figures would not be affine in the parameters). The frame's inertia scale enters only when the
frame rotates: not at level hover.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from smqtool.errors import BudgetError
from smqtool.model.platform import Platform
from smqtool.robust.spec import Uncertainty

FloatArray = NDArray[np.float64]

__all__ = ["MAX_VERTICES", "Vertex", "degraded", "hull_rows", "hover_wrenches", "vertices"]

#: Vertices at most (payload 16 x mass 2 x disturbance 64 = 2,048 for the largest set a file can give).
MAX_VERTICES = 4096
_E3 = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Vertex:
    """One vertex of the parameter set (the witness of a robust figure).

    Attributes
    ----------
    mass_scale : float
    payload_kg : float
    payload_com_m : ndarray, shape (3,)
        F_O [m].
    force_N, torque_Nm : ndarray, shape (3,)
        The disturbance wrench [N, N m].
    """

    mass_scale: float
    payload_kg: float
    payload_com_m: FloatArray
    force_N: FloatArray
    torque_Nm: FloatArray

    def to_dict(self) -> dict[str, Any]:
        """JSON object of ``robust.witness``."""
        return {
            "mass_scale": self.mass_scale,
            "payload_kg": self.payload_kg,
            "payload_com_m": self.payload_com_m.tolist(),
            "disturbance_force_N": self.force_N.tolist(),
            "disturbance_torque_Nm": self.torque_Nm.tolist(),
        }


def degraded(platform: Platform, u: Uncertainty) -> Platform:
    """The design at the lowest corner of its thrust bounds and joint ranges (module docstring)."""
    star = u.thrust_scale.get("*", (1.0, 1.0))[0]
    quads = tuple(
        replace(
            q,
            max_thrust=q.max_thrust * u.thrust_scale.get(q.name, (star, 1.0))[0],
            joint_range=q.joint_range + u.joint_range_delta[0],
        )
        for q in platform.quadrotors
    )
    return replace(platform, quadrotors=quads)


def _corners(half: FloatArray) -> list[FloatArray]:
    """Corners of the box ``[-half, half]`` (3,), one per distinct sign pattern (a zero half-width: one)."""
    axes = [(-h, h) if h > 0 else (0.0,) for h in half]
    return [np.array(c) for c in itertools.product(*axes)]


def vertices(u: Uncertainty) -> list[Vertex]:
    """Every vertex of the parameter set (module docstring), mass scale x payload x disturbance."""
    lo, hi = u.payload_com_min, u.payload_com_max
    coms = [np.array(c) for c in itertools.product(*[sorted({a, b}) for a, b in zip(lo, hi, strict=True)])]
    payloads: list[tuple[float, FloatArray]] = []
    for m in sorted(set(u.payload_mass)):
        payloads += [(m, np.zeros(3))] if m == 0 else [(m, c) for c in coms]
    out = [
        Vertex(k, m, r, f, t)
        for k in sorted(set(u.mass_scale))
        for m, r in payloads
        for f in _corners(u.force_half_width)
        for t in _corners(u.torque_half_width)
    ]
    if len(out) > MAX_VERTICES:  # cannot happen with a file's keys (2 x 16 x 64 at most): a guard, not a cut
        raise BudgetError("uncertainty", f"{len(out)} vertices exceed the budget of {MAX_VERTICES}")
    return out


def hover_wrenches(platform: Platform, verts: list[Vertex]) -> FloatArray:
    """The wrench hovering needs at each vertex, shape (m, 6), F_O about the nominal x_c [N, N m]."""
    g = platform.gravity
    k = np.array([v.mass_scale for v in verts])
    m = np.array([v.payload_kg for v in verts])
    r = np.array([v.payload_com_m for v in verts]).reshape(-1, 3)
    W = np.zeros((len(verts), 6))
    W[:, :3] = -((k * platform.mbar + m) * g)[:, None] * _E3[None, :] - np.array([v.force_N for v in verts])
    W[:, 3:] = -(m * g)[:, None] * np.cross(r - platform.x_c, _E3) - np.array([v.torque_Nm for v in verts])
    return W


#: Columns of the hover wrench that only the disturbance moves (fx, fy, tau_z): the rest (fz, tau_x,
#: tau_y, and any offset column after them) also carry the platform's and the payload's weight.
DISTURBANCE_ONLY = (0, 1, 5)


def hull_rows(X: FloatArray, groups: tuple[tuple[int, ...], ...]) -> NDArray[np.intp]:
    """Rows of the distinct points X (m, d) that may be vertices of their convex hull: every vertex is kept.

    A function concave in the points (a ray length, a margin, a ray length minus an affine offset) has
    its minimum over X at a vertex of conv(X): the robust figures need only these rows. When X is the
    Cartesian product of its projections on the column groups (the disturbance box against the weight
    and payload columns, :data:`DISTURBANCE_ONLY`), the vertices are the products of the projections'
    vertices, each found in its own affine hull (dimension <= 4 here; qhull keeps the points it finds
    coplanar with a facet too). Otherwise, or where qhull fails, every row is kept (no pruning, still exact).
    """
    m = X.shape[0]
    parts = [np.unique(X[:, list(g)], axis=0, return_inverse=True) for g in groups]
    if int(np.prod([len(p[0]) for p in parts])) != m:  # not the product of its projections
        return np.arange(m)
    keep = np.ones(m, dtype=bool)
    for P, inv in parts:
        keep &= np.isin(inv.reshape(-1), _hull_vertices(P))
    return np.flatnonzero(keep)


def _hull_vertices(P: FloatArray) -> NDArray[np.intp]:
    """Indices of the rows of the distinct points P (k, d) that may be vertices of conv(P) (a superset)."""
    k = P.shape[0]
    Y = P - P.mean(axis=0)
    _, sv, Vt = np.linalg.svd(Y, full_matrices=False)
    scale = max(float(np.abs(P).max()), 1.0)
    r = int(np.sum(sv > 1e-11 * scale))
    if r == 0:
        return np.arange(k)
    Z = Y @ Vt[:r].T
    if r == 1:
        z = Z[:, 0]
        tol = 1e-12 * scale
        return np.flatnonzero((z <= z.min() + tol) | (z >= z.max() - tol))
    if k <= r + 1 or r > 4:
        return np.arange(k)
    try:
        h = ConvexHull(Z, qhull_options="Qc")
    except QhullError:
        return np.arange(k)
    out = set(h.vertices.tolist())
    if len(h.coplanar):
        out |= set(h.coplanar[:, 0].tolist())
    return np.array(sorted(out), dtype=np.intp)
