"""Base class of the compiled allocators (barrier, dual, closed form): input checks, results, SOCP hand-over, batches.

A subclass supplies its kernel (:meth:`CompiledAllocator._run_one`,
:meth:`CompiledAllocator._run_many`), the length of its solver-specific row
block (``extra``, layout in :mod:`smqtool.allocation.kernels.layout`) and the
words of its verdicts (:meth:`CompiledAllocator._optimal_reason`,
:meth:`CompiledAllocator._infeasible_reason`), optionally a way to finish an
SOCP answer exactly (:meth:`CompiledAllocator._polish`). This class holds what
they share:

- wrench checks at the API boundary (shape, NaN/inf -> :class:`~smqtool.errors.ArgumentError`);
- result objects from kernel rows;
- wrenches beyond any possible thrust (kernel status TOO_LARGE): infeasible, with the bound as evidence;
- the hand-over of undecided rows (BOUNDARY, FAILED, INACCURATE) to the SOCP (Clarabel).
  A hand-over answer counts only if the subclass's polish makes it exact, or it meets the
  documented tolerances (``EQ_TOL``, ``CONE_TOL``) as it is or after projecting each Lambda_i
  onto its sector; otherwise the row is UNDECIDED, never OPTIMAL. A Clarabel failure is
  UNDECIDED too;
- the batch plumbing (stacked arrays, hand-overs row by row).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.kernels import core
from smqtool.allocation.kernels.dual_newton import project
from smqtool.allocation.kernels.layout import Offsets, offsets
from smqtool.allocation.kernels.record import AllocatorData, no_kernel
from smqtool.allocation.result import AllocationResult, AllocationStatus, check_wrench, fill_row, meets_tolerance
from smqtool.allocation.socp_clarabel import ClarabelAllocator
from smqtool.errors import SolverError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = ["BatchRows", "CompiledAllocator", "relabel_socp"]

#: ``(feasible, undecided, Lambda, cost, tilt, thrust_use, handed)``, see :meth:`CompiledAllocator.solve_batch`.
BatchRows = tuple[BoolArray, BoolArray, FloatArray, FloatArray, FloatArray, FloatArray, int]

_WHY = {
    core.BOUNDARY: "near the boundary of the feasible set, {name} undecided",
    core.FAILED: "{name} failed",
    core.INACCURATE: "{name} answer missed the tolerance of (10), a cone or a bound",
}


class CompiledAllocator(ABC):
    """Shared part of the compiled allocators (see the module docstring).

    Parameters
    ----------
    platform : Platform
    extra : int
        Length of the solver-specific block of the kernel's output row.
    """

    name = "compiled"

    def __init__(self, platform: Platform, extra: int) -> None:
        self.platform = platform
        self.n = platform.n
        self._lay: Offsets = offsets(self.n, extra)
        self._width = self._lay.width
        self._x0 = self._lay.extra - self._lay.cost  # the solver block in ``out[cost:]``
        self._names = [q.name for q in platform.quadrotors]
        self._fallback: ClarabelAllocator | None = None
        #: Bounds of ``beyond_thrust``: sum lambda_bar_i [N] and sum |d_i| lambda_bar_i [N m].
        self.fmax = float(np.sum(platform.max_thrust))
        self.tmax = float(np.sum(np.linalg.norm(platform.d, axis=1) * platform.max_thrust))
        self._cos, self._sin = np.cos(platform.joint_range), np.sin(platform.joint_range)

    # ---- to be supplied by the subclasses ----------------------------------------------------
    def kernel_data(self) -> AllocatorData:
        """The record of this allocator's kernel in the compiled closed loop (none by default: Python solves)."""
        return no_kernel(self.n)

    @abstractmethod
    def _run_one(self, Uv: FloatArray, out: FloatArray) -> int:
        """Run the kernel on one wrench, filling the row ``out``; return its status code."""

    @abstractmethod
    def _run_many(self, W: FloatArray, outs: FloatArray, status: NDArray[np.int64]) -> None:
        """Run the parallel kernel on the rows of W (m, 6), filling ``outs`` and ``status``."""

    @abstractmethod
    def _optimal_reason(self, tail: Sequence[float]) -> tuple[str, int]:
        """Reason and iteration count of an OPTIMAL row from ``tail`` (Python floats), its solver block first."""

    @abstractmethod
    def _infeasible_reason(self, Uv: FloatArray, st: int, out: FloatArray) -> tuple[str, int]:
        """Reason (the evidence) and iteration count of an INFEASIBLE (or OUT_OF_RANGE) row."""

    def _polish(self, Uv: FloatArray, r: AllocationResult, why: str) -> AllocationResult | None:
        """Finish a feasible SOCP answer r exactly (a result), or None when it cannot (default)."""
        return None

    # ---- shared -------------------------------------------------------------------------------
    def _socp(self) -> ClarabelAllocator:
        """The SOCP used for hand-overs, built on first use."""
        if self._fallback is None:
            self._fallback = ClarabelAllocator(self.platform)
        return self._fallback

    def solve(self, U: ArrayLike) -> AllocationResult:
        """Allocate one wrench.

        Parameters
        ----------
        U : array_like, shape (6,)
            Wrench [u_f; u_tau], F_O at the system CoM [N, N m].

        Returns
        -------
        AllocationResult
            ``solver`` is this solver's name, or ``socp`` for a hand-over (see the module notes).

        Raises
        ------
        ArgumentError
            Wrong shape, NaN or infinite entries.
        """
        Uv = check_wrench(U)
        out = np.empty(self._width)
        return self._result(Uv, self._run_one(Uv, out), out)

    def _result(self, Uv: FloatArray, st: int, out: FloatArray) -> AllocationResult:
        """Result object from one kernel output row ``out`` (a fresh array: its views are kept)."""
        if st == core.OPTIMAL:
            # cost, flags, count and the solver block as Python floats in one call (numpy scalars are slow here)
            tail = out[self._lay.cost :].tolist()
            reason, iters = self._optimal_reason(tail[self._x0 :])
            return self._row_result(Uv, out, tail, reason, iters)
        if st == core.INFEASIBLE or st == core.OUT_OF_RANGE:
            reason, iters = self._infeasible_reason(Uv, st, out)
            return self._no_allocation(Uv, AllocationStatus.INFEASIBLE, reason, iters)
        if st == core.TOO_LARGE:
            return self._no_allocation(Uv, AllocationStatus.INFEASIBLE, self._too_large(Uv), 0)
        return self._hand_over(Uv, st)

    def _no_allocation(
        self, Uv: FloatArray, status: AllocationStatus, reason: str, iters: int, solver: str | None = None
    ) -> AllocationResult:
        return AllocationResult.build(self.platform, Uv, None, solver or self.name, status, reason, iters)

    def _too_large(self, Uv: FloatArray) -> str:
        fu, tu = float(np.max(np.abs(Uv[:3]))), float(np.max(np.abs(Uv[3:])))
        if fu > self.fmax:
            return f"|u_f|_inf = {fu:.3g} N exceeds the total thrust sum lambda_bar_i = {self.fmax:.4g} N"
        return f"|u_tau|_inf = {tu:.3g} N m exceeds sum |d_i| lambda_bar_i = {self.tmax:.4g} N m"

    def _row_result(
        self, U: FloatArray, out: FloatArray, tail: Sequence[float], reason: str, iterations: int
    ) -> AllocationResult:
        """An OPTIMAL result from one output row ``out`` (a fresh array: its views are kept).

        ``tail`` is ``out[cost:]`` as Python floats: cost, active flags (2n), their number, ...
        """
        lay, n, names = self._lay, self.n, self._names
        active: list[str] = []
        if tail[2 * n + 1]:
            for i in range(n):
                if tail[1 + 2 * i]:
                    active.append(f"{names[i]}:thrust")
                if tail[2 + 2 * i]:
                    active.append(f"{names[i]}:joint")
        return AllocationResult.trusted(
            U,
            reason,
            solver=self.name,
            iterations=iterations,
            cost=tail[0],
            thrust=out[lay.thrust : lay.thrust + n],
            tilt=out[lay.tilt : lay.tilt + n],
            thrust_use=out[lay.thrust_use : lay.thrust_use + n],
            tilt_use=out[lay.tilt_use : lay.tilt_use + n],
            active=tuple(active),
            violation=out[lay.viol : lay.viol + 3],
            _Lambda=out[: 3 * n].reshape(n, 3),
        )

    def _hand_over(self, Uv: FloatArray, st: int) -> AllocationResult:
        """BOUNDARY / FAILED / INACCURATE: solve with the SOCP, polish or verify its answer, say so."""
        why = _WHY.get(st, "{name}: status " + str(st)).format(name=self.name)
        try:
            r = self._socp().solve(Uv)
        except SolverError as exc:
            return self._no_allocation(Uv, AllocationStatus.UNDECIDED, f"{why}; socp failed ({exc})", 0, "socp")
        if not r.feasible:
            return self._no_allocation(Uv, r.status, f"{why}; socp: {r.status_text}", r.iterations, "socp")
        done = self._polish(Uv, r, why)
        if done is not None:
            return done
        if not meets_tolerance(Uv, r.violation):
            fixed = self._project(Uv, r, why)
            if fixed is not None:
                return fixed
            reason = (
                f"{why}; socp: {r.reason} with violations {np.array2string(r.violation, precision=1)} N, above "
                f"the tolerances ({core.EQ_TOL:g} max(1, |U|), {core.CONE_TOL:g} N)"
            )
            return self._no_allocation(Uv, AllocationStatus.UNDECIDED, reason, r.iterations, "socp")
        return relabel_socp(Uv, r, f"{why}; socp: {r.reason}")

    def _project(self, Uv: FloatArray, r: AllocationResult, why: str) -> AllocationResult | None:
        """r's allocation with each Lambda_i projected onto its sector K_i, if that meets the tolerances.

        An interior-point answer misses the cones by about its tolerance (1e-9 N); the Euclidean
        projection (closed form) moves each Lambda_i by about as much, so (10) stays within
        ``EQ_TOL max(1, |U|_inf)`` unless B is ill-conditioned. None when it does not.
        """
        p = self.platform
        L = np.array(r.Lambda_stored, dtype=float)
        x, J = np.empty(3), np.empty((3, 3))
        for i in range(self.n):
            project(L[i, 0], L[i, 1], L[i, 2], p.p[i], self._cos[i], self._sin[i], p.max_thrust[i], x, J)
            L[i] = x
        reason = f"{why}; socp: {r.reason}, projected onto the sectors"
        res = AllocationResult.build(p, Uv, L, "socp", AllocationStatus.OPTIMAL, reason, r.iterations)
        return res if meets_tolerance(Uv, res.violation) else None

    def solve_batch(self, W: FloatArray) -> BatchRows:
        """Allocate the rows of W (m, 6) [N, N m] in parallel (cold starts); W is checked by the caller.

        Returns
        -------
        feasible : (m,) bool
        undecided : (m,) bool
            Rows no solver could decide (not feasible either).
        Lambda : (m, n, 3) [N], zeros where not feasible
        cost : (m,) [N^2], +inf where not feasible
        tilt : (m, n) [rad], zeros where not feasible
        thrust_use : (m, n), zeros where not feasible
        handed : int
            Number of samples handed to the SOCP.
        """
        m, n, lay = W.shape[0], self.n, self._lay
        outs = np.empty((m, self._width))
        status = np.empty(m, dtype=np.int64)
        self._run_many(W, outs, status)
        L = outs[:, : 3 * n].reshape(m, n, 3)
        tilt = outs[:, lay.tilt : lay.tilt + n]
        tu = outs[:, lay.thrust_use : lay.thrust_use + n]
        cost = outs[:, lay.cost]
        feas = status == core.OPTIMAL
        undecided = np.zeros(m, dtype=bool)
        hand = np.flatnonzero((status == core.BOUNDARY) | (status == core.FAILED) | (status == core.INACCURATE))
        for i in hand:
            fill_row(self._hand_over(W[i], int(status[i])), int(i), feas, undecided, L, cost, tilt, tu)
        return feas, undecided, L, cost, tilt, tu, int(hand.size)


def relabel_socp(
    U: FloatArray, r: AllocationResult, reason: str, res: AllocationResult | None = None
) -> AllocationResult:
    """A hand-over: solver ``socp``, r's status and iterations, the given reason, res's figures (default r)."""
    f = r if res is None else res
    return AllocationResult(
        U=U,
        status=r.status,
        reason=reason,
        solver="socp",
        iterations=r.iterations,
        cost=f.cost,
        thrust=f.thrust,
        tilt=f.tilt,
        thrust_use=f.thrust_use,
        tilt_use=f.tilt_use,
        active=f.active,
        violation=f.violation,
        _Lambda=f.Lambda_stored,
    )
