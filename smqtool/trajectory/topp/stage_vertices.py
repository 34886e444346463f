"""The stage SOCPs of a time-optimal retiming that must hold at several parameter vertices at once.

A robust retiming (:mod:`smqtool.robust.time_optimal`) asks, at every stage, for one (u, x) =
(s_ddot, s_dot^2) such that every vertex v of an uncertainty set has an allocation of its own
wrench ``U_v = a_v u + b_v x + c_v`` with its own thrust vectors Lambda_v in the (degraded, shrunk)
sectors: the vertices as extra constraints of the same SOCP (:class:`~smqtool.trajectory.topp.stage.StageSolver`
with ``slots = k``).

Putting every vertex into every SOCP would make each one V times larger. Instead each stage is
solved by **constraint generation**, which gives the same optimum: solve with a working set W of
vertices (carried over from the previous stage), then test every other vertex's wrench at the
optimum(s) with the fast batch allocator (the same sets, shrunk by the safety margin); the vertices
outside join W and the stage is solved again. A relaxation (fewer constraints) has an optimum at
least as good, so when its optimum is admissible for every vertex it is the optimum of the full
problem; an empty relaxation means an empty full problem. W only grows within a stage and has at
most V members, so the loop ends. Slot counts are rounded up to powers of two (unused slots repeat a
member of W: a repeated constraint changes nothing), and one solver per slot count is built once.

Differences to the paper: none of this is in the paper (see :mod:`smqtool.trajectory.topp.reachability`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import allocate_batch
from smqtool.model.platform import Platform
from smqtool.trajectory.status import StageStatus
from smqtool.trajectory.topp.path_dynamics import PathDynamics
from smqtool.trajectory.topp.stage import End, StageSolver, ToppLimits, stage_ends

FloatArray = NDArray[np.float64]

__all__ = ["VertexStageSolver", "shrunk"]

#: Vertices added to the working set per round at most (the most violated first).
ADD_PER_ROUND = 4
#: Working-set size above which the members not at a limit at the last optimum are dropped.
KEEP_AT_MOST = 8
#: Utilisation counted as "at a limit" when trimming the working set.
ACTIVE_USE = 1.0 - 1e-4


def shrunk(platform: Platform, safety: float) -> Platform:
    """The design with every sector shrunk by the safety margin: (1 - S) lambda_bar_i, (1 - S) phi_i."""
    quads = tuple(
        replace(q, max_thrust=q.max_thrust * (1.0 - safety), joint_range=q.joint_range * (1.0 - safety))
        for q in platform.quadrotors
    )
    return replace(platform, quadrotors=quads)


class VertexStageSolver:
    """Stage SOCPs admissible at every vertex (module docstring); the interface of ``StageSolver``.

    Parameters
    ----------
    platform : Platform
        The design whose sectors every vertex must respect (the degraded design of a robust retiming).
    limits : ToppLimits
    Dv, Dvn : PathDynamics
        The vertices' path dynamics at the grid points, seen from the right and from the left:
        ``a``, ``b``, ``c`` of shape (V, m, 6), F_O [N, N m]; ``s`` and ``points`` as the nominal ones.
    """

    def __init__(self, platform: Platform, limits: ToppLimits, Dv: PathDynamics, Dvn: PathDynamics) -> None:
        self.platform = platform
        self.limits = limits
        self.Dv, self.Dvn = Dv, Dvn
        self.n_vertices = int(Dv.a.shape[0])
        self.check_platform = shrunk(platform, limits.safety)
        self._solvers: dict[int, StageSolver] = {}
        self.work: list[int] = [0]
        #: Constraint-generation rounds beyond the first, over all stages (for the report).
        self.extra_rounds = 0
        #: Largest working set used.
        self.max_working_set = 1
        self._spent = 0

    @property
    def solves(self) -> int:
        """SOCPs solved so far, over every slot count."""
        return self._spent + sum(s.solves for s in self._solvers.values())

    def _solver(self, k: int) -> StageSolver:
        slots = 1 << max(k - 1, 0).bit_length()
        if slots not in self._solvers:
            self._solvers[slots] = StageSolver(self.platform, self.limits, slots)
        return self._solvers[slots]

    def _select(self, ends: list[End], W: list[int], slots: int) -> list[End]:
        idx = np.array(W + [W[0]] * (slots - len(W)))
        return [(A[idx], Bx[idx], C[idx], *rest) for A, Bx, C, *rest in ends]  # type: ignore[misc]

    def _violators(self, ends: list[End], points: list[tuple[float, float]], W: list[int]) -> list[int]:
        """Vertices outside W whose wrench at one of the optima has no allocation, the most violated first."""
        others = np.setdiff1d(np.arange(self.n_vertices), W)
        if others.size == 0:
            return []
        rows = [A[others] * u + Bx[others] * x + C[others] for (u, x) in points for A, Bx, C, *_ in ends]
        U = np.concatenate(rows)
        a = allocate_batch(self.check_platform, U)
        bad = ~np.asarray(a.feasible, dtype=bool)
        if not bad.any():
            return []
        # rank by how far the wrench is from the working set's (a cheap proxy; exactness does not depend on it)
        ref = np.mean([A[W] * u + Bx[W] * x + C[W] for (u, x) in points for A, Bx, C, *_ in ends], axis=(0, 1))
        gap = np.where(bad, np.linalg.norm(U - ref, axis=1), -np.inf).reshape(-1, others.size).max(axis=0)
        order = np.argsort(-gap)
        return [int(others[k]) for k in order[:ADD_PER_ROUND] if np.isfinite(gap[k])]

    def _trim(self, ends: list[End], points: list[tuple[float, float]], W: list[int]) -> None:
        """Keep the working set for the next stage; drop members not at a limit when it grew large."""
        self.max_working_set = max(self.max_working_set, len(W))
        if len(W) <= KEEP_AT_MOST:
            self.work = W
            return
        idx = np.array(W)
        U = np.concatenate([A[idx] * u + Bx[idx] * x + C[idx] for (u, x) in points for A, Bx, C, *_ in ends])
        a = allocate_batch(self.check_platform, U)
        use = np.where(a.feasible, np.maximum(a.thrust_use, a.tilt_use).max(axis=1), np.inf)
        active = use.reshape(-1, idx.size).max(axis=0) >= ACTIVE_USE
        self.work = [w for w, on in zip(W, active, strict=True) if on] or W[:1]

    def holds_at_rest(self, D: PathDynamics, i: int) -> bool:
        """Is every vertex's static wrench c_v at grid point i feasible (as ``StageSolver.holds_at_rest``)?"""
        at = self.Dv.at(i)
        return self._max_u(at, at, 0, 0.0, 1.0, 0.0, 0.0) is not None

    def x_range(
        self, D: PathDynamics, Dn: PathDynamics, i: int, d2: float, lo: float, hi: float
    ) -> tuple[float, float] | None:
        """[min x, max x] admissible at every vertex on interval i (``D``, ``Dn``: the nominal ones, unused)."""
        ends = stage_ends(self.Dv, self.Dvn, i, d2)
        W = list(self.work)
        where = f"stage {i} (s = {self.Dv.s[i]:.6g})"
        while True:
            solver = self._solver(len(W))
            r = solver.x_range_ends(self._select(ends, W, solver.slots), d2, lo, hi, where)
            if r is None:
                return None
            new = self._violators(ends, solver.last, W)
            if not new:
                self._trim(ends, solver.last, W)
                return r
            W += new
            self.extra_rounds += 1

    def max_u(
        self, D: PathDynamics, Dn: PathDynamics, i: int, x: float, d2: float, lo: float, hi: float
    ) -> tuple[float, StageStatus] | None:
        """Largest u admissible at every vertex on interval i with x fixed; None when none."""
        return self._max_u(self.Dv, self.Dvn, i, x, d2, lo, hi)

    def _max_u(
        self, Dv: PathDynamics, Dvn: PathDynamics, i: int, x: float, d2: float, lo: float, hi: float
    ) -> tuple[float, StageStatus] | None:
        ends = stage_ends(Dv, Dvn, i, d2)
        W = list(self.work)
        where = f"stage {i} (s = {Dv.s[i]:.6g})"
        while True:
            solver = self._solver(len(W))
            r = solver.max_u_ends(self._select(ends, W, solver.slots), x, d2, lo, hi, where)
            if r is None:
                return None
            new = self._violators(ends, solver.last, W)
            if not new:
                self._trim(ends, solver.last, W)
                return r
            W += new
            self.extra_rounds += 1
