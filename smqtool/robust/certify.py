"""Robust certification of a task: feasible at every sample for every parameter of an uncertainty set.

The required wrench of a task (:func:`smqtool.trajectory.inverse_dynamics.required_wrench`, about
the design's nominal CoM x_c in F_O) at a parameter ``p = (k, s_J, m, q = m rho, f, tau)``
(mass scale, inertia scale, payload mass and moment about x_c, disturbance) is, per sample,

    u_f   = k mbar (a - g_b) + m (a - g_b) + omega_dot x q + omega x (omega x q) - F_e,f - f
    u_tau = s_J (Jbar omega_dot - (Jbar omega) x omega) + q x (a - g_b) + T - F_e,tau - tau

with ``a = v_c_dot + omega x v_c`` and ``g_b = g R^T e3`` in F_O, and ``T = J_p omega_dot +
omega x (J_p omega)``, ``J_p = m (|rho|^2 I - rho rho^T)`` the payload's own inertia about x_c.
Everything but T is affine in p, so a sample is feasible for every p exactly when it is feasible at
every vertex (:mod:`smqtool.robust.vertices`). T is quadratic in rho and vanishes when the frame
does not rotate (omega = omega_dot = 0: hover, translational tasks at a fixed attitude: **exact**).
Where the task rotates and the set has a payload, T is bounded by a box (interval arithmetic over
m and the box of rho) added as a torque disturbance in F_O, where the torque-disturbance box is
also bounded by a body-frame box: sound, but **conservative** (a "not certified" may be a false
alarm); the result says which. A world-frame disturbance is rotated into F_O at every sample (a
box's vertices map to the vertices of its image, so the exact case stays exact).

Difference to the paper: none of this is in the paper; ``mass_scale`` scales mbar and
``inertia_scale`` the locked inertia Jbar (both of the platform without the payload).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import allocate_batch
from smqtool.errors import BudgetError, TaskError
from smqtool.limits import DEFAULT_RATE
from smqtool.model.platform import Platform
from smqtool.robust.spec import Uncertainty
from smqtool.robust.uncertainty_file import check_against
from smqtool.robust.vertices import Vertex, degraded, vertices
from smqtool.trajectory.feasibility import dense_times
from smqtool.trajectory.inverse_dynamics import RequiredWrench, external_wrench_body, required_wrench
from smqtool.trajectory.tasks.task import Task
from smqtool.wrenchset.reference.clarabel_socp import Projector

FloatArray = NDArray[np.float64]

__all__ = ["RobustCertification", "RobustWitness", "robust_certify", "vertex_wrenches"]

#: Vertex-sample pairs allocated at most (about 4 us each).
MAX_ROWS = 20_000_000
#: Rotation below this (|omega|, |omega_dot| at every sample) counts as none [rad/s, rad/s^2].
ROTATION_TOL = 1e-12


@dataclass(frozen=True)
class RobustWitness:
    """Where a robust certificate fails: the vertex, the time and the quadrotor."""

    vertex: Vertex
    inertia_scale: float
    time_s: float
    quadrotor: str
    reason: str

    def to_dict(self) -> dict[str, Any]:
        """JSON object of ``robust.witness``."""
        return {**self.vertex.to_dict(), "inertia_scale": self.inertia_scale, "time_s": self.time_s,
                "quadrotor": self.quadrotor, "reason": self.reason}  # fmt: skip


@dataclass(frozen=True)
class RobustCertification:
    """A task's robust certificate (module docstring).

    Attributes
    ----------
    certified : bool
        Feasible at every sample (and the dense between-sample grid) at every vertex.
    exact : bool
        False when the payload's own inertia term was bounded (a rotating task with a payload):
        then "certified" holds for every parameter, but "not certified" may be a false alarm.
    n_vertices, n_samples : int
    witness : RobustWitness or None
        The first failing (vertex, time, quadrotor); None when certified.
    """

    task: str
    design: str
    uncertainty: str
    certified: bool
    exact: bool
    n_vertices: int
    n_samples: int
    witness: RobustWitness | None

    @property
    def verdict(self) -> str:
        """``certified``, ``not certified`` or ``not certified (conservative)``."""
        if self.certified:
            return "certified"
        return "not certified" if self.exact else "not certified (conservative: may be a false alarm)"

    def to_dict(self) -> dict[str, Any]:
        """The ``robust`` object of ``certify-trajectory --uncertainty --json``."""
        return {
            "uncertainty": self.uncertainty,
            "certified": self.certified,
            "exact": self.exact,
            "verdict": self.verdict,
            "vertices": self.n_vertices,
            "samples": self.n_samples,
            "witness": None if self.witness is None else self.witness.to_dict(),
        }


def _payload_inertia_box(W: RequiredWrench, x_c: FloatArray, u: Uncertainty) -> FloatArray:
    """Half-widths (m, 3) [N m] of a box around 0 containing T (module docstring) at every sample.

    |J_p| <= m_max max_rho |rho|^2 (spectral norm), so |T| <= m_max r^2 (|omega_dot| + |omega|^2)
    bounds every component.
    """
    corners = np.array(list(itertools.product(*zip(u.payload_com_min, u.payload_com_max, strict=True))))
    r2 = float(np.max(np.sum((corners - x_c) ** 2, axis=1)))
    w, wd = W.xi[:, 3:], W.xi_dot[:, 3:]
    b = u.payload_mass[1] * r2 * (np.linalg.norm(wd, axis=1) + np.sum(w * w, axis=1))
    return np.repeat(b[:, None], 3, axis=1)


def vertex_wrenches(
    platform: Platform, task: Task, times: FloatArray, u: Uncertainty
) -> tuple[Iterator[tuple[Vertex, float, FloatArray, FloatArray]], int, bool]:
    """The required wrench at every vertex: an iterator of ``(vertex, inertia scale, U_static, U_dyn)``.

    U_static (m, 6) holds gravity, the task's external wrench and the disturbance; U_dyn (m, 6) the
    inertial terms, which scale as 1/alpha^2 under uniform time scaling (docs/conventions.md §7).

    Returns the iterator, the number of vertices and whether the result is exact. Where the payload
    term T is bounded (module docstring), its box widens the torque-disturbance box at every sample,
    with the same corner signs: no extra vertices.
    """
    W = required_wrench(platform, task, times)
    R, v_c, w = W.R, W.xi[:, :3], W.xi[:, 3:]
    vd, wd = W.xi_dot[:, :3], W.xi_dot[:, 3:]
    acc = vd + np.cross(w, v_c)  # a, F_O: scales as 1/alpha^2 under uniform time scaling
    g_b = platform.gravity * R[:, 2, :]  # g R^T e3, F_O
    Fe = external_wrench_body(platform, task, R)
    J = platform.Jbar
    tau_J = wd @ J.T - np.cross(w @ J.T, w)
    spin = max(float(np.max(np.abs(w), initial=0.0)), float(np.max(np.abs(wd), initial=0.0)))
    exact = not (spin > ROTATION_TOL and u.payload_mass[1] > 0)
    if exact:
        verts = vertices(u)
        T_half = D_half = np.zeros((times.size, 3))
    else:  # body-frame boxes, every torque axis with both signs: the payload term, and the disturbance box
        # (a world box seen in F_O lies in the body box of half-widths |R^T| tau_half)
        verts = vertices(replace(u, torque_half_width=np.ones(3)))
        T_half = _payload_inertia_box(W, platform.x_c, u)  # dynamic: scales as 1/alpha^2
        world = u.disturbance_frame == "world"
        D_half = (
            np.einsum("mji,j->mi", np.abs(R), u.torque_half_width)
            if world
            else np.tile(u.torque_half_width, (times.size, 1))
        )
    scales = sorted(set(u.inertia_scale))

    def to_body(x: FloatArray) -> FloatArray:
        """A disturbance vector (3,) of the file's frame in F_O at every sample, shape (m, 3)."""
        if u.disturbance_frame == "world":
            return np.asarray(np.einsum("mji,j->mi", R, x), dtype=float)
        return np.broadcast_to(x, (times.size, 3))

    def each() -> Iterator[tuple[Vertex, float, FloatArray, FloatArray]]:
        for v in verts:
            q = v.payload_kg * (v.payload_com_m - platform.x_c)
            mass = v.mass_scale * platform.mbar + v.payload_kg
            f_dyn = mass * acc + np.cross(wd, q) + np.cross(w, np.cross(w, q))
            f_st = -mass * g_b - to_body(v.force_N)
            sign = np.sign(v.torque_Nm)  # a body-frame corner when not exact
            tau_st = to_body(v.torque_Nm) if exact else sign * D_half  # (m, 3)
            tau_dyn = 0.0 if exact else sign * T_half
            for sJ in scales:
                Ud = np.column_stack([f_dyn, sJ * tau_J + np.cross(q, acc) - tau_dyn])
                Us = np.column_stack([f_st, np.cross(q, -g_b) - tau_st]) - Fe
                yield v, sJ, Us, Ud

    return each(), len(verts) * len(scales), exact


def robust_certify(
    platform: Platform, task: Task, u: Uncertainty, samples: int | None = None, rate: float | None = None
) -> RobustCertification:
    """Certify a task for every parameter of the uncertainty set (module docstring).

    The samples are the task's (``samples``/``rate`` as for ``certify-trajectory``) plus the dense
    between-sample grid of the nominal certificate; every vertex's wrench at every one of them is
    allocated for the degraded design (lowest thrust and joint-range corner), vertex by vertex, and
    the first infeasible (vertex, sample) is the witness.

    Raises
    ------
    DesignError
        The uncertainty file does not fit the design.
    TaskError
        A rank-5 design (not supported by the robust certificate yet) or a task the design cannot fly.
    BudgetError
        More than :data:`MAX_ROWS` vertex-sample pairs.
    """
    check_against(u, platform)
    if platform.actuation.rank < 6:
        why = "robust certification needs a fully actuated design (rank 6)"
        raise TaskError(task.spec.source or task.name, "", why)
    times = task.times(samples, rate if samples is not None or rate is not None else DEFAULT_RATE)
    dense = dense_times(task, times)
    grid = times if dense is None else np.union1d(times, dense)
    P = degraded(platform, u)
    each, V, exact = vertex_wrenches(platform, task, grid, u)
    if V * grid.size > MAX_ROWS:
        raise BudgetError(
            "--uncertainty", f"{V} vertices x {grid.size} samples exceed the budget of {MAX_ROWS:.0e} allocations"
        )
    for v, sJ, Us, Ud in each:
        U = Us + Ud
        a = allocate_batch(P, U)
        if not a.feasible.all():
            i = int(np.flatnonzero(~a.feasible)[0])
            quad, why = _limiting(P, U[i])
            witness = RobustWitness(v, sJ, float(grid[i]), quad, why)
            return RobustCertification(task.name, platform.name, u.name, False, exact, V, grid.size, witness)
    return RobustCertification(task.name, platform.name, u.name, True, exact, V, grid.size, None)


def _limiting(P: Platform, Uk: FloatArray) -> tuple[str, str]:
    """The quadrotor that limits an infeasible wrench Uk (6,), and by how much it is outside.

    The projection SOCP gives the nearest feasible wrench (scaled metric); its allocation names the
    quadrotor closest to a limit there (thrust bound or joint cone).
    """
    pr = Projector(P)(Uk)
    a = allocate_batch(P, pr.point[None])
    why = f"outside the feasible set by {pr.upper:.4g} N (scaled metric)"
    if not a.feasible[0]:
        return "-", why
    use = np.maximum(a.thrust_use[0], a.tilt_use[0])
    q = int(np.argmax(use))
    limit = "thrust" if a.thrust_use[0, q] >= a.tilt_use[0, q] else "joint-range"
    return P.quadrotors[q].name, f"{why}; at the nearest feasible wrench {P.quadrotors[q].name} is at its {limit} limit"
