"""The robust uniform time scale: the smallest alpha that certifies a task for every parameter of a set.

At a parameter p the required wrench along the path is ``U_static(p) + beta U_dyn(p)`` with
``beta = 1 / alpha^2`` (docs/conventions.md §7), both parts affine in p
(:func:`smqtool.robust.certify.vertex_wrenches`). For a fixed beta the feasible parameters form a
convex set, so beta is feasible for every p exactly when it is feasible at every vertex; hence
``min_p beta_max(p) = min_v beta_max(v)``, and the robust alpha is the largest vertex alpha,
**exactly** (or conservatively, as the certificate, for rotating tasks with a payload).

``min_v min_t beta_max`` over all vertex-sample rows is bracketed by the certified ray shooting of
:func:`smqtool.trajectory.beta_max.min_beta_rays`; the retimed task is then certified robustly from
scratch at alpha (stepping alpha up by ``ALPHA_MARGIN`` at most 6 times), and must not certify at
``BELOW_FACTOR * alpha``. A row whose static part is within the nominal rule's 1e-6 of the set's
limit while the task moves there is "impossible", as for the nominal time scale
(:func:`smqtool.trajectory.feasibility.static_inside`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import allocate_batch
from smqtool.errors import BudgetError, SolverError
from smqtool.limits import DEFAULT_RATE
from smqtool.model.platform import Platform
from smqtool.robust.certify import RobustCertification, robust_certify, vertex_wrenches
from smqtool.robust.spec import Uncertainty
from smqtool.robust.uncertainty_file import check_against
from smqtool.robust.vertices import Vertex, degraded
from smqtool.trajectory.beta_max import min_beta_rays
from smqtool.trajectory.feasibility import dense_times, static_inside
from smqtool.trajectory.tasks.task import Task
from smqtool.trajectory.time_scaling import ALPHA_MARGIN, BELOW_FACTOR

FloatArray = NDArray[np.float64]

__all__ = ["MAX_ROWS", "RobustTimeScale", "robust_time_scale"]

#: Vertex-sample rows held at once (6 floats each, twice): about 0.5 GB at most.
MAX_ROWS = 5_000_000


@dataclass(frozen=True)
class RobustTimeScale:
    """The robust alpha, or why there is none.

    Attributes
    ----------
    alpha : float or None
        The smallest uniform time scale certified for every parameter; None when the task's static
        part is infeasible at some vertex (no time scaling helps) or the task does not move.
    reason : str
    vertex : Vertex or None
        The vertex that sets alpha (or makes it impossible).
    time_s : float or None
        Where along the task (in the task's own time) [s].
    exact : bool
    check : RobustCertification or None
        The robust certificate of the task retimed by alpha.
    """

    alpha: float | None
    reason: str
    vertex: Vertex | None
    time_s: float | None
    exact: bool
    check: RobustCertification | None

    def to_dict(self) -> dict[str, Any]:
        """The ``robust`` part of ``certify-trajectory --time-scale --uncertainty --json``."""
        return {
            "alpha": self.alpha,
            "reason": self.reason,
            "exact": self.exact,
            "witness": None if self.vertex is None else {**self.vertex.to_dict(), "time_s": self.time_s},
            "retimed_certified": None if self.check is None else self.check.certified,
        }


def robust_time_scale(
    platform: Platform, task: Task, u: Uncertainty, samples: int | None = None, rate: float | None = None
) -> RobustTimeScale:
    """The smallest alpha certified for every parameter of ``u`` (module docstring).

    Raises
    ------
    BudgetError
        More than :data:`MAX_ROWS` vertex-sample rows.
    SolverError
        The retimed task does not certify at the alpha found (a numerical inconsistency).
    """
    check_against(u, platform)
    user = task.times(samples, rate if samples is not None or rate is not None else DEFAULT_RATE)
    dense = dense_times(task, user)
    grid = user if dense is None else dense
    P = degraded(platform, u)
    each, V, exact = vertex_wrenches(platform, task, grid, u)
    if V * grid.size > MAX_ROWS:
        raise BudgetError("--uncertainty", f"{V} vertices x {grid.size} samples exceed the budget of {MAX_ROWS:.0e}")
    parts = list(each)
    verts: list[Vertex] = [v for v, _, _, _ in parts]
    Us = np.concatenate([s for _, _, s, _ in parts])
    Ud = np.concatenate([d for _, _, _, d in parts])
    m = grid.size

    def where(row: int) -> tuple[Vertex, float]:
        return verts[row // m], float(grid[row % m])

    static = allocate_batch(P, Us).feasible
    if not static.all():
        v, t = where(int(np.flatnonzero(~static)[0]))
        why = f"the static part is infeasible at t = {t:.3f} s for a vertex of the set: no time scaling helps"
        return RobustTimeScale(None, why, v, t, exact, None)
    scale = 1.0 + np.abs(Us).max(axis=1)
    active = np.flatnonzero(np.abs(Ud).max(axis=1) > 1e-9 * scale)
    if active.size == 0:
        return RobustTimeScale(None, "the task does not move: any speed is feasible", None, None, exact, None)
    edge = ~static_inside(P, Us[active], "auto")  # the nominal rule (docs/conventions.md §7.3): no room to move
    if edge.any():
        v, t = where(int(active[int(np.flatnonzero(edge)[0])]))
        why = f"at t = {t:.3f} s the task moves while a vertex's static part is at the limit of the set: impossible"
        return RobustTimeScale(None, why, v, t, exact, None)
    br = min_beta_rays(P, np.ascontiguousarray(Us[active]), np.ascontiguousarray(Ud[active]), "auto")
    if br is None:
        raise SolverError("robust time scaling: the rays did not apply (a degenerate vertex set)")
    v, t = where(int(active[br.index]))
    n = user.size
    alpha = (1.0 + ALPHA_MARGIN) / math.sqrt(br.lo)
    for _ in range(6):
        check = robust_certify(platform, task.retimed(alpha), u, samples=n)
        if check.certified:
            below = robust_certify(platform, task.retimed(alpha * BELOW_FACTOR), u, samples=n)
            tight = "" if not below.certified else f" (also certified at {BELOW_FACTOR:g} alpha: not tight)"
            why = f"alpha = {alpha:.6g}: set by t = {t:.3f} s at the witness vertex{tight}"
            return RobustTimeScale(alpha, why, v, t, exact, check)
        alpha *= 1.0 + ALPHA_MARGIN
    raise SolverError(f"task {task.name} retimed by alpha = {alpha:.6g} did not certify robustly")
