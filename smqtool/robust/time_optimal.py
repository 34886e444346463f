"""Time-optimal retiming against the robust constraint: one speed profile feasible at every vertex.

Along a task's geometric path the required wrench at a parameter ``p = (k, s_J, m, q = m rho, f,
tau)`` of an uncertainty set (:mod:`smqtool.robust.certify`: mass scale, inertia scale, payload mass
and moment about the nominal CoM x_c, disturbance) is, with u = s_ddot, x = s_dot^2 and the path
kinematics of :func:`~smqtool.trajectory.topp.path_dynamics.path_kinematics` (omega = w1 s_dot,
omega_dot = w1 u + w2 x, the CoM acceleration R^T x_c'' = A1 u + A2 x with A1 = R^T x_c', A2 =
R^T x_c'', g_b = g R^T e3, all in F_O),

    U_p = a_p u + b_p x + c_p,   M = k mbar + m,
    a_p = [M A1 + w1 x q ;  s_J Jbar w1 + q x A1]
    b_p = [M A2 + w2 x q + w1 x (w1 x q) ;  s_J (Jbar w2 - (Jbar w1) x w1) + q x A2]
    c_p = [-M g_b - F_e,f - f_b ;  -q x g_b - F_e,tau - tau_b]

(f_b, tau_b the disturbance in F_O: rotated from F_W at every grid point for a world-frame box).
Every coefficient is affine in p, so for one (u, x) the wrench is feasible for every p of the set
exactly when it is at every vertex (𝒰 convex), and the degraded thrust bounds and joint ranges give
every vertex the same smaller sectors (nested sets: the lowest corner, :func:`~smqtool.robust.vertices.degraded`).
The retiming is then the ordinary TOPP-RA-style reachability (:mod:`smqtool.trajectory.topp.reachability`)
with one (u, x) per stage for all vertices, each vertex with its own thrust vectors in the same SOCP
(:mod:`smqtool.trajectory.topp.stage_vertices`: solved by constraint generation, which gives the same
optimum as all vertices at once). So the profile is the time-optimal one of the discretised robust
problem: it is never faster than the nominal one, nor than any single vertex retimed on its own.

**Exact only where the frame does not rotate, or without a payload.** A payload's own inertia
``J_p = m (|rho|^2 I - rho rho^T)`` is quadratic in its position and enters as ``J_p omega_dot +
omega x (J_p omega)``: the robust certificate bounds it by a box and says "conservative"; the
retiming refuses such a task with one line (a bound that depends on |s_ddot| would make the stage
constraints depend on the sign of u) and points to ``--time-scale``, whose robust alpha is sound there.

Differences to the paper: none of this is in the paper.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import allocate_batch
from smqtool.errors import InfeasibleError, SolverError, TaskError
from smqtool.model.platform import Platform
from smqtool.robust.certify import ROTATION_TOL, RobustCertification, robust_certify
from smqtool.robust.spec import Uncertainty
from smqtool.robust.uncertainty_file import check_against
from smqtool.robust.vertices import Vertex, degraded, vertices
from smqtool.trajectory.tasks.task import Task
from smqtool.trajectory.topp.path_dynamics import (
    GeometricPath,
    PathDynamics,
    geometric_path,
    path_dynamics,
    path_kinematics,
)
from smqtool.trajectory.topp.reachability import ToppLimits, ToppResult, grid_points, profile_with
from smqtool.trajectory.topp.retime import write_retimed_task
from smqtool.trajectory.topp.stage_vertices import VertexStageSolver, shrunk

FloatArray = NDArray[np.float64]

__all__ = ["RobustRetiming", "RobustTimeOptimalRun", "check_exact", "robust_time_optimal",
           "run_robust_time_optimal", "vertex_path_dynamics"]  # fmt: skip

#: Certification oversampling of the written task (as the nominal ``--time-optimal``).
CHECK_FACTOR = 4
_SUFFIX = "robust-time-optimal"


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(np.cross(a, b), dtype=float)


def vertex_path_dynamics(
    platform: Platform, path: GeometricPath, s: FloatArray, u: Uncertainty, side: str = "right"
) -> tuple[PathDynamics, list[tuple[Vertex, float]], bool]:
    """a_v, b_v, c_v (module docstring) of every distinct vertex at the grid points ``s`` (m,).

    Returns
    -------
    dynamics : PathDynamics
        ``a``, ``b``, ``c`` of shape (V, m, 6), F_O about the nominal x_c [N, N m]; ``s``, ``R``,
        ``points`` those of the nominal path.
    vertices : list of (Vertex, float)
        The V vertices and their inertia scales (vertices with equal coefficients on both sides
        kept once: e.g. the inertia scales of a task that does not rotate).
    rotates : bool
        The frame rotates somewhere on the path.
    """
    k = path_kinematics(platform, path, s, side)
    R, w1, w2 = k.R, k.w1, k.w2
    A1 = np.einsum("mji,mj->mi", R, k.x1)
    A2 = np.einsum("mji,mj->mi", R, k.x2)
    g_b = platform.gravity * R[:, 2, :]
    e3_b = R[:, 2, :]
    J = platform.Jbar
    tJa, tJb = w1 @ J.T, w2 @ J.T - _cross(w1 @ J.T, w1)
    world = u.disturbance_frame == "world"

    def body(x: FloatArray) -> FloatArray:
        return np.asarray(np.einsum("mji,j->mi", R, x), dtype=float) if world else np.broadcast_to(x, A1.shape)

    rows_a, rows_b, rows_c, which = [], [], [], []
    for v in vertices(u):
        q = v.payload_kg * (v.payload_com_m - platform.x_c)
        M = v.mass_scale * platform.mbar + v.payload_kg
        qa, qb = _cross(w1, np.broadcast_to(q, w1.shape)), _cross(w2, np.broadcast_to(q, w2.shape))
        fa, fb = M * A1 + qa, M * A2 + qb + _cross(w1, qa)
        c = np.zeros_like(A1, shape=(A1.shape[0], 6))
        c[:, :3] = -M * platform.gravity * e3_b - body(v.force_N)  # the nominal G(R) at k = 1, m = 0 (bit for bit)
        c[:, 3:] = -_cross(np.broadcast_to(q, g_b.shape), g_b) - body(v.torque_Nm)
        c = c - k.ext
        for sJ in sorted(set(u.inertia_scale)):
            rows_a.append(np.column_stack([fa, sJ * tJa + _cross(np.broadcast_to(q, A1.shape), A1)]))
            rows_b.append(np.column_stack([fb, sJ * tJb + _cross(np.broadcast_to(q, A2.shape), A2)]))
            rows_c.append(c)
            which.append((v, float(sJ)))
    a, b, cc = np.stack(rows_a), np.stack(rows_b), np.stack(rows_c)
    spin = max(float(np.max(np.abs(w1), initial=0.0)), float(np.max(np.abs(w2), initial=0.0)))
    D = PathDynamics(k.points.s, a, b, cc, R, k.points)
    return D, which, spin > ROTATION_TOL


@dataclass(frozen=True)
class RobustRetiming:
    """A robust time-optimal profile (module docstring).

    Attributes
    ----------
    result : ToppResult
        The profile (its ``dynamics`` are the nominal design's).
    uncertainty : str
    n_vertices : int
        Distinct vertices constrained (after merging equal ones).
    witness : Vertex
        The vertex at its limit at the most grid points of the profile (the binding one).
    witness_inertia_scale : float
    binding_vertices : int
        Vertices at their limit at some grid point.
    max_working_set, extra_rounds : int
        The constraint generation's largest working set and its rounds beyond the first.
    """

    result: ToppResult
    uncertainty: str
    n_vertices: int
    witness: Vertex
    witness_inertia_scale: float
    binding_vertices: int
    max_working_set: int
    extra_rounds: int


def _binding(check: Platform, Dv: PathDynamics, res: ToppResult) -> tuple[int, int]:
    """The vertex at its limit at the most grid points (largest utilisation per point), and how many ever are."""
    u = np.r_[res.sddot, res.sddot[-1]]
    x = res.sdot**2
    U = Dv.a * u[None, :, None] + Dv.b * x[None, :, None] + Dv.c  # (V, m, 6)
    V, m = U.shape[:2]
    a = allocate_batch(check, U.reshape(-1, 6))
    use = np.where(a.feasible, np.maximum(a.thrust_use, a.tilt_use).max(axis=1), 2.0).reshape(V, m)
    top = np.argmax(use, axis=0)
    counts = np.bincount(top, minlength=V)
    return int(np.argmax(counts)), int(np.count_nonzero(counts))


def check_exact(platform: Platform, task: Task, u: Uncertainty, grid: int = 200) -> tuple[GeometricPath, FloatArray]:
    """Refuse what the robust retiming cannot do exactly, before any work; returns the path and its grid.

    Raises
    ------
    DesignError
        The uncertainty file does not fit the design.
    TaskError
        A rank-5 design, a task without a path, or a task whose frame rotates (on the grid) with a
        payload in the set (module docstring: not exact, refused).
    ArgumentError
        An impossible grid.
    """
    check_against(u, platform)
    where = task.spec.source or task.name
    if platform.actuation.rank < 6:
        raise TaskError(where, "", "robust retiming needs a fully actuated design (rank 6)")
    path = geometric_path(task)
    s = grid_points(path, grid)
    if u.payload_mass[1] > 0:
        k = path_kinematics(platform, path, s)
        if max(float(np.max(np.abs(k.w1), initial=0.0)), float(np.max(np.abs(k.w2), initial=0.0))) > ROTATION_TOL:
            raise TaskError(where, "attitude", "the frame rotates and the uncertainty set has a payload: its own "
                            "inertia is quadratic in its position, so a robust --time-optimal would not be exact "
                            "(refused); --time-scale gives a sound (conservative) robust alpha")  # fmt: skip
    return path, s


def robust_time_optimal(
    platform: Platform, task: Task, u: Uncertainty, grid: int = 200, limits: ToppLimits | None = None
) -> RobustRetiming:
    """The time-optimal profile of ``task``'s path feasible at every vertex of ``u`` (module docstring).

    Raises
    ------
    DesignError
        The uncertainty file does not fit the design.
    TaskError
        A rank-5 design, a task without a path, or a rotating task with a payload (not exact: refused).
    InfeasibleError
        No robust retiming exists (e.g. a vertex cannot be held at rest).
    ArgumentError
        Impossible grid or limits.
    """
    path, s = check_exact(platform, task, u, grid)
    lim = limits or ToppLimits()
    lim.validate()
    Dv, which, _ = vertex_path_dynamics(platform, path, s, u)
    Dvn = vertex_path_dynamics(platform, path, s, u, side="left")[0]
    flat = np.concatenate([X.reshape(X.shape[0], -1) for X in (Dv.a, Dv.b, Dv.c, Dvn.a, Dvn.b, Dvn.c)], axis=1)
    keep = np.sort(np.unique(flat, axis=0, return_index=True)[1])
    Dv, Dvn = (PathDynamics(D.s, D.a[keep], D.b[keep], D.c[keep], D.R, D.points) for D in (Dv, Dvn))
    which = [which[k] for k in keep]
    P = degraded(platform, u)
    solver = VertexStageSolver(P, lim, Dv, Dvn)
    try:
        res = profile_with(solver, path, path_dynamics(platform, path, s), path_dynamics(platform, path, s, "left"),
                           lim, mvc=False)  # fmt: skip
    except InfeasibleError as exc:
        raise InfeasibleError(f"{exc} (at some vertex of {u.name})") from None
    w, bound = _binding(shrunk(P, lim.safety), Dv, res)
    return RobustRetiming(res, u.name, len(which), which[w][0], which[w][1], bound, solver.max_working_set,
                          solver.extra_rounds)  # fmt: skip


@dataclass(frozen=True)
class RobustTimeOptimalRun:
    """A robust retiming, written as ``<task>-robust-time-optimal.{yaml,csv}`` and certified robustly.

    Attributes
    ----------
    retiming : RobustRetiming or None
        None when no robust retiming exists (``reason`` says why; nothing is written).
    reason : str
        One sentence for people.
    runtime_cpu : float
        CPU time of the retiming (``time.process_time``) [s].
    check : RobustCertification or None
        :func:`~smqtool.robust.certify.robust_certify` of the written task at ``check_samples``
        (None when its allocation failed: ``check_error``).
    check_error : str
    check_samples : int
    nominal_duration : float or None
        The nominal time-optimal duration on the same grid, when the caller has it [s].
    outputs : dict of str to str
        ``robust_retimed_task`` (YAML) and ``robust_retimed_csv``.
    """

    retiming: RobustRetiming | None
    reason: str
    runtime_cpu: float
    check: RobustCertification | None
    check_error: str
    check_samples: int
    nominal_duration: float | None
    outputs: dict[str, str]
    uncertainty: str = ""

    @property
    def certified(self) -> bool:
        """The written task certifies for every parameter of the set."""
        return self.check is not None and self.check.certified

    def to_dict(self) -> dict[str, Any]:
        """The ``robust.time_optimal`` JSON object (stable keys: null where there is no retiming; no NaN)."""
        r = self.retiming
        res = r.result if r is not None else None
        nom = self.nominal_duration
        return {
            "uncertainty": self.uncertainty,
            "exact": True,
            "retimed": r is not None,
            "reason": self.reason,
            "vertices": r.n_vertices if r else None,
            "grid_intervals": int(res.s.size - 1) if res else None,
            "safety": res.limits.safety if res else None,
            "duration_s": res.duration if res else None,
            "nominal_duration_s": nom,
            "ratio_to_nominal": res.duration / nom if res and nom else None,
            "witness": {**r.witness.to_dict(), "inertia_scale": r.witness_inertia_scale} if r else None,
            "binding_vertices": r.binding_vertices if r else None,
            "working_set_max": r.max_working_set if r else None,
            "extra_rounds": r.extra_rounds if r else None,
            "socp_solves": res.solves if res else None,
            "runtime_cpu_s": self.runtime_cpu,
            "check_samples": self.check_samples,
            "retimed_certified": self.check.certified if self.check else None,
            "retimed_verdict": self.check.verdict if self.check else None,
            "retimed_error": self.check_error or None,
            "robust_retimed_task": self.outputs.get("robust_retimed_task"),
            "robust_retimed_csv": self.outputs.get("robust_retimed_csv"),
        }


def run_robust_time_optimal(
    platform: Platform,
    task: Task,
    u: Uncertainty,
    folder: Path,
    limits: ToppLimits,
    grid: int = 200,
    nominal_duration: float | None = None,
) -> RobustTimeOptimalRun:
    """Retime robustly, write ``<task>-robust-time-optimal.{csv,yaml}`` into ``folder``, certify it robustly.

    When no robust retiming exists the run has ``retiming = None`` and the reason (a verdict, not
    bad input); nothing is written.

    Raises
    ------
    TaskError, DesignError, ArgumentError
        As :func:`robust_time_optimal`.
    """
    t0 = time.process_time()
    try:
        r = robust_time_optimal(platform, task, u, grid, limits)
    except InfeasibleError as exc:
        why = "no robust retiming: " + str(exc).removeprefix("no retiming exists: ")
        return RobustTimeOptimalRun(None, why, time.process_time() - t0, None, "", 0, nominal_duration, {}, u.name)
    cpu = time.process_time() - t0
    res = r.result
    header = (
        f"Task {task.name} ({task.spec.source}) retimed time-optimally for every vertex of {u.name} by smqtool "
        f"certify-trajectory --uncertainty --time-optimal\nfor design {platform.name}: grid {res.s.size - 1} "
        f"intervals, safety {limits.safety:g}, duration {res.duration:.6f} s"
    )
    yaml_path, csv_path, retimed = write_retimed_task(platform, res, geometric_path(task), folder, header, _SUFFIX)
    n = CHECK_FACTOR * (res.s.size - 1) + 1
    check, err = None, ""
    try:
        check = robust_certify(platform, retimed, u, samples=n)
    except SolverError as exc:
        err = str(exc)
    outputs = {"robust_retimed_task": str(yaml_path), "robust_retimed_csv": str(csv_path)}
    why = f"{res.duration:.6g} s for every vertex of {u.name} ({r.n_vertices} vertices, exact)"
    return RobustTimeOptimalRun(r, why, cpu, check, err, n, nominal_duration, outputs, u.name)
