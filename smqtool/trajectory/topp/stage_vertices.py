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
problem; an empty relaxation means an empty full problem. The optimum of a convex problem in the two
variables (u, x) is held by few constraints, so each round W keeps only the members whose allocation
equations have non-zero duals at the optimum (plus the new violators): the optimum gets worse from
round to round, and after ``DROP_ROUNDS`` rounds W only grows, so the loop ends. At most
``MAX_SLOTS`` vertices go into one SOCP (a ``BudgetError`` beyond: cvxpy's compilation grows fast).
Slot counts are rounded up to powers of two (unused slots repeat a member of W: a repeated
constraint changes nothing), and one solver per slot count is built once.

Differences to the paper: none of this is in the paper (see :mod:`smqtool.trajectory.topp.reachability`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import allocate_batch
from smqtool.errors import BudgetError, SolverError
from smqtool.model.platform import Platform
from smqtool.trajectory.status import StageStatus
from smqtool.trajectory.topp.path_dynamics import PathDynamics
from smqtool.trajectory.topp.stage import End, StageSolver, ToppLimits, stage_ends

FloatArray = NDArray[np.float64]

__all__ = ["VertexStageSolver", "shrunk"]

R = TypeVar("R")

#: Vertices added to the working set per round at most (the most violated first).
ADD_PER_ROUND = 4
#: A working-set member holds the optimum when its dual exceeds this fraction of the largest.
ACTIVE_DUAL = 1e-6
#: Rounds of a stage in which members not at a limit are dropped (then the working set only grows).
DROP_ROUNDS = 20
#: Vertices in one stage SOCP at most (cvxpy's compilation grows fast with it).
MAX_SLOTS = 32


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

    @property
    def solves(self) -> int:
        """SOCPs solved so far, over every slot count."""
        return sum(s.solves for s in self._solvers.values())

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

    @staticmethod
    def _active(solver: StageSolver, W: list[int]) -> list[int]:
        """The members of W that hold the last optimum: their allocation equations have non-zero duals.

        A vertex whose wrench is strictly inside the set has thrusts inside their sectors, so its cone
        duals vanish and with them (B of full rank) the duals of its equations (interior-point solutions
        are strictly complementary). Relative threshold :data:`ACTIVE_DUAL`.
        """
        d = solver.duals[: len(W)].copy()
        if solver.slots > len(W):  # the padding repeats W[0]: its dual may sit on a copy
            d[0] = max(d[0], float(np.max(solver.duals[len(W) :])))
        top = float(np.max(d)) if d.size else 0.0
        on = d > ACTIVE_DUAL * top if top > 0 else np.ones(len(W), dtype=bool)
        return [w for w, keep in zip(W, on, strict=True) if keep] or W[:1]

    def _generate(self, solve: Callable[[StageSolver, list[End]], R | None], ends: list[End]) -> R | None:
        """Constraint generation (module docstring) for one stage SOCP; ``solve`` runs it on selected ends.

        After each round the working set keeps only the members that hold the optimum (:meth:`_active`),
        plus the new violators (the optimum of a 2-variable convex problem is held by few constraints).
        After :data:`DROP_ROUNDS` rounds nothing is dropped any more, so the loop ends (at most one round
        per vertex after that).
        """
        W = list(self.work)
        for rounds in range(self.n_vertices + DROP_ROUNDS + 1):
            if len(W) > MAX_SLOTS:
                raise BudgetError("--uncertainty", f"a stage needs {len(W)} vertices at once (more than {MAX_SLOTS})")
            solver = self._solver(len(W))
            r = solve(solver, self._select(ends, W, solver.slots))
            if r is None:
                return None
            new = self._violators(ends, solver.last, W)
            keep = self._active(solver, W) if len(W) > 1 else W
            self.max_working_set = max(self.max_working_set, len(W))
            if not new:
                self.work = keep
                return r
            W = (keep if rounds < DROP_ROUNDS else W) + new
            self.extra_rounds += 1
        raise SolverError("robust stage: constraint generation did not end")  # cannot happen: W only grows late

    def holds_at_rest(self, D: PathDynamics, i: int) -> bool:
        """Is every vertex's static wrench c_v at grid point i feasible (as ``StageSolver.holds_at_rest``)?"""
        at = self.Dv.at(i)
        return self._max_u(at, at, 0, 0.0, 1.0, 0.0, 0.0) is not None

    def x_range(
        self, D: PathDynamics, Dn: PathDynamics, i: int, d2: float, lo: float, hi: float
    ) -> tuple[float, float] | None:
        """[min x, max x] admissible at every vertex on interval i (``D``, ``Dn``: the nominal ones, unused)."""
        where = f"stage {i} (s = {self.Dv.s[i]:.6g})"
        return self._generate(lambda sv, e: sv.x_range_ends(e, d2, lo, hi, where), stage_ends(self.Dv, self.Dvn, i, d2))

    def max_u(
        self, D: PathDynamics, Dn: PathDynamics, i: int, x: float, d2: float, lo: float, hi: float
    ) -> tuple[float, StageStatus] | None:
        """Largest u admissible at every vertex on interval i with x fixed; None when none."""
        return self._max_u(self.Dv, self.Dvn, i, x, d2, lo, hi)

    def _max_u(
        self, Dv: PathDynamics, Dvn: PathDynamics, i: int, x: float, d2: float, lo: float, hi: float
    ) -> tuple[float, StageStatus] | None:
        where = f"stage {i} (s = {Dv.s[i]:.6g})"
        return self._generate(lambda sv, e: sv.max_u_ends(e, x, d2, lo, hi, where), stage_ends(Dv, Dvn, i, d2))
