"""Solver choice and the batch allocation API (hot path of trajectory certification).

``allocate(platform, U)`` allocates one wrench, ``make_allocator(platform)``
returns a reusable (warm-started) allocator with ``.solve(U)``, and
``allocate_batch(platform, U)`` allocates an array of wrenches at once into a
:class:`BatchAllocation` of stacked arrays (numba-parallel over samples for
the compiled solvers).

Solvers (``solver=``):

``socp``
    The SOCP (9)-(12) through Clarabel's own API, matrices built once
    (:class:`~smqtool.allocation.socp_clarabel.ClarabelAllocator`); the reference.
    Works for every design, including rank-5 ones.
``barrier``
    The paper's reduced barrier method, rank-6 designs
    (:class:`~smqtool.allocation.barrier.BarrierAllocator`).
``dual``
    Semismooth Newton on the (at most 6-dimensional) Lagrange dual, every design
    (:class:`~smqtool.allocation.dual.DualAllocator`; not in the paper).
``closed-form``
    The S2Q clamp solution, two quadrotors with joint axes perpendicular to
    the bar (:class:`~smqtool.allocation.closed_form.ClosedFormAllocator`).
``auto``
    The fastest valid one: ``closed-form`` when eligible, else ``dual``.
    ``dual`` beats ``barrier`` on every bundled rank-6 design, by the most on
    wrenches that press on a limit, and Clarabel everywhere
    (``tests/benchmarks/bench_allocation.py``).
"""

from __future__ import annotations

import weakref
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Protocol

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.barrier import BarrierAllocator
from smqtool.allocation.closed_form import ClosedFormAllocator, closed_form_eligible
from smqtool.allocation.dual import DualAllocator
from smqtool.allocation.kernels import core
from smqtool.allocation.kernels.record import AllocatorData
from smqtool.allocation.result import AllocationResult, AllocationStatus
from smqtool.allocation.socp_clarabel import ClarabelAllocator
from smqtool.errors import ArgumentError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = ["SOLVERS", "Allocator", "BatchAllocation", "allocate", "allocate_batch", "choose_solver", "make_allocator"]

#: Solver names accepted by ``solver=`` (and ``smqtool allocate --solver``).
SOLVERS = ("auto", "socp", "barrier", "dual", "closed-form")

#: Batches with at least this many wrenches run on all numba threads (see
#: :data:`smqtool.allocation.kernels.core.PARALLEL_MIN`, where the measurement is).
PARALLEL_MIN = core.PARALLEL_MIN


@contextmanager
def _threads_for(m: int) -> Iterator[None]:
    """Run the enclosed numba-parallel call on one thread when m < PARALLEL_MIN (thread-local setting)."""
    if m >= PARALLEL_MIN:
        yield
        return
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(old)


class Allocator(Protocol):
    """Anything with a ``solve(U) -> AllocationResult`` method, a ``name`` and a ``kernel_data()`` record.

    ``kernel_data()`` gives the :class:`~smqtool.allocation.kernels.record.AllocatorData` the compiled
    closed loop runs (:func:`~smqtool.allocation.kernels.record.no_kernel` for an allocator without one).
    """

    name: str

    def solve(self, U: ArrayLike) -> AllocationResult: ...

    def kernel_data(self) -> AllocatorData: ...


@dataclass(frozen=True)
class BatchAllocation:
    """Allocations of m wrenches (Eqs. (9)-(12)), stacked.

    Attributes
    ----------
    U : ndarray, shape (m, 6)
        Wrenches asked for, F_O at the system CoM x_c [N, N m].
    feasible : ndarray, shape (m,), bool
        Whether each wrench can be produced inside every cone and bound.
    Lambda : ndarray, shape (m, n, 3)
        Optimal thrust vectors, F_O [N]. Rows of infeasible samples are zeros:
        they are NOT allocations; always read them together with ``feasible``.
    cost : ndarray, shape (m,)
        1/2 |Lambda|^2 [N^2] (Eq. (9)); +inf where infeasible.
    thrust_use : ndarray, shape (m, n)
        |Lambda_i| / lambda_bar_i (1 = at the thrust bound); 0 where infeasible.
    tilt_use : ndarray, shape (m, n)
        tilt_i / phi_i (1 = at the joint limit); 0 where infeasible.
    tilt : ndarray, shape (m, n)
        Angle between Lambda_i and its joint axis p_i [rad]; 0 where infeasible.
    solver : str
        The solver that produced the batch, e.g. ``barrier``; ``barrier+socp``
        when some samples were handed to the SOCP (see the solver's notes).
    undecided : ndarray, shape (m,), bool
        Samples no solver could decide (``AllocationStatus.UNDECIDED``): not feasible,
        but not proved infeasible either. All False when not given.
    """

    U: FloatArray
    feasible: BoolArray
    Lambda: FloatArray
    cost: FloatArray
    thrust_use: FloatArray
    tilt_use: FloatArray
    tilt: FloatArray
    solver: str
    undecided: BoolArray = field(default=None)  # type: ignore[arg-type]  # filled in __post_init__

    def __post_init__(self) -> None:
        if self.undecided is None:
            object.__setattr__(self, "undecided", np.zeros(self.feasible.shape, dtype=bool))

    @property
    def m(self) -> int:
        """Number of samples m."""
        return int(self.U.shape[0])


def choose_solver(platform: Platform, solver: str = "auto") -> str:
    """Resolve ``solver`` (``auto`` or a solver name) to the solver that will run.

    Parameters
    ----------
    platform : Platform
    solver : str
        One of :data:`SOLVERS`.

    Returns
    -------
    str
        The concrete solver name.

    Raises
    ------
    ArgumentError
        Unknown solver name, or a solver that cannot handle this design.
    """
    if solver not in SOLVERS:
        raise ArgumentError("solver", f"unknown solver {solver!r} (choose from {', '.join(SOLVERS)})")
    if solver == "socp":
        return solver
    cf_reason = closed_form_eligible(platform)
    rank = platform.actuation.rank
    if solver == "auto":
        if cf_reason is None:
            return "closed-form"
        return "dual"
    if solver == "closed-form" and cf_reason is not None:
        raise ArgumentError("solver", f"solver closed-form cannot handle {platform.name}: {cf_reason}")
    if solver == "barrier" and rank != 6:
        raise ArgumentError(
            "solver",
            f"solver {solver} cannot handle {platform.name}: it needs rank B = 6 (this design has rank {rank})",
        )
    return solver


_CACHE: weakref.WeakKeyDictionary[Platform, dict[str, Any]] = weakref.WeakKeyDictionary()


def _cached(platform: Platform, name: str) -> Any:
    """One allocator per (platform, solver), built on first use (allocate / allocate_batch)."""
    per = _CACHE.setdefault(platform, {})
    if name not in per:
        per[name] = _build(platform, name)
    return per[name]


def _resolve(platform: Platform, solver: str) -> str:
    """:func:`choose_solver`, memoised per platform (it runs an SVD of B)."""
    per = _CACHE.setdefault(platform, {})
    key = "choice:" + solver
    if key not in per:
        per[key] = choose_solver(platform, solver)
    return str(per[key])


def _build(platform: Platform, name: str) -> Any:
    if name == "barrier":
        return BarrierAllocator(platform)
    if name == "dual":
        return DualAllocator(platform)
    if name == "closed-form":
        return ClosedFormAllocator(platform)
    return ClarabelAllocator(platform)


def make_allocator(platform: Platform, solver: str = "auto") -> Allocator:
    """A reusable allocator for ``platform``: ``.solve(U) -> AllocationResult``.

    The allocator keeps its problem data (and, for iterative solvers, the last
    solution as a warm start), so build it once and call ``solve`` in loops.
    """
    return _build(platform, choose_solver(platform, solver))


def allocate(
    platform: Platform, U: ArrayLike, solver: str = "auto", warm_start: ArrayLike | None = None
) -> AllocationResult:
    """Allocate one wrench U (Eqs. (9)-(12)).

    Parameters
    ----------
    platform : Platform
    U : array_like, shape (6,)
        Wrench [u_f; u_tau], F_O at the system CoM [N, N m].
    solver : str
        See :data:`SOLVERS`.
    warm_start : array_like, shape (n, 3), optional
        A previous allocation (thrust vectors, F_O [N]) to start from;
        used by the iterative solvers, ignored by the others.

    Returns
    -------
    AllocationResult
    """
    alloc = _cached(platform, _resolve(platform, solver))
    if warm_start is not None and isinstance(alloc, BarrierAllocator):
        return alloc.solve(U, warm_start=warm_start)
    return alloc.solve(U)


def _as_wrenches(U: ArrayLike) -> FloatArray:
    W = np.asarray(U, dtype=float)
    if W.ndim == 1:
        W = W.reshape(1, -1)
    if W.ndim != 2 or W.shape[1] != 6:
        raise ArgumentError("U", f"wrenches must have shape (m, 6), got {np.shape(U)}")
    if not np.all(np.isfinite(W)):
        raise ArgumentError("U", "wrenches contain NaN or infinite values")
    return np.ascontiguousarray(W)


def _batch_by_loop(platform: Platform, W: FloatArray, allocator: Allocator) -> BatchAllocation:
    m, n = W.shape[0], platform.n
    feas = np.zeros(m, dtype=bool)
    und = np.zeros(m, dtype=bool)
    L = np.zeros((m, n, 3))
    cost = np.full(m, np.inf)
    tilt = np.zeros((m, n))
    for k in range(m):
        r = allocator.solve(W[k])
        und[k] = r.status is AllocationStatus.UNDECIDED
        if r.feasible:
            feas[k] = True
            L[k] = r.Lambda
            cost[k] = r.cost
            tilt[k] = r.tilt
    return _assemble(platform, W, feas, und, L, cost, tilt, allocator.name)


def _assemble(
    platform: Platform,
    W: FloatArray,
    feas: BoolArray,
    und: BoolArray,
    L: FloatArray,
    cost: FloatArray,
    tilt: FloatArray,
    solver: str,
    tu: FloatArray | None = None,
) -> BatchAllocation:
    if tu is None:
        tu = np.sqrt(np.einsum("mij,mij->mi", L, L)) / platform.max_thrust
    au = tilt / platform.joint_range
    return BatchAllocation(W, feas, L, cost, tu, au, tilt, solver, und)


def allocate_batch(platform: Platform, U: ArrayLike, solver: str = "auto") -> BatchAllocation:
    """Allocate m wrenches at once.

    Parameters
    ----------
    platform : Platform
    U : array_like, shape (m, 6)
        Wrenches, F_O at the system CoM [N, N m].
    solver : str
        See :data:`SOLVERS`. ``barrier``, ``dual`` and ``closed-form`` run compiled
        (numba; in parallel from :data:`PARALLEL_MIN` wrenches on); ``socp``
        loops over the samples.

    Returns
    -------
    BatchAllocation
        ``solver`` is e.g. ``dual+socp`` when the solver handed samples near the
        boundary of the feasible set to the SOCP (see :mod:`smqtool.allocation.dual`).

    Raises
    ------
    ArgumentError
        Wrong shape, NaN/inf entries, unknown or inapplicable solver.
    """
    W = _as_wrenches(U)
    name = _resolve(platform, solver)
    alloc = _cached(platform, name)
    if name == "socp":
        return _batch_by_loop(platform, W, alloc)
    with _threads_for(W.shape[0]):
        feas, und, L, cost, tilt, tu, handed = alloc.solve_batch(W)
    return _assemble(platform, W, feas, und, L, cost, tilt, name if handed == 0 else f"{name}+socp", tu)
