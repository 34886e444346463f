"""Optimal thrust allocation (9)-(12): SOCP reference, reduced barrier method, dual Newton, S2Q closed form, batch API.

Layout: ``socp_cvxpy`` / ``socp_clarabel`` (the SOCP through cvxpy / Clarabel's own API),
``barrier``, ``dual``, ``closed_form`` (the compiled solvers, all subclasses of
``compiled.CompiledAllocator``; their numba kernels in ``kernels/``), ``result``
(result object and :class:`AllocationStatus`) and ``batch`` (solver choice, batch API).

``SocpAllocator`` (cvxpy) is imported lazily, so that code using only the
batch API or the compiled solvers does not pay for importing cvxpy.
"""

from typing import Any

from smqtool.allocation.batch import (
    SOLVERS,
    BatchAllocation,
    allocate,
    allocate_batch,
    choose_solver,
    make_allocator,
)
from smqtool.allocation.result import AllocationResult, AllocationStatus, constraint_violation

__all__ = [
    "SOLVERS",
    "AllocationResult",
    "AllocationStatus",
    "BatchAllocation",
    "SocpAllocator",
    "allocate",
    "allocate_batch",
    "choose_solver",
    "constraint_violation",
    "make_allocator",
]


def __getattr__(name: str) -> Any:
    if name == "SocpAllocator":
        from smqtool.allocation.socp_cvxpy import SocpAllocator

        return SocpAllocator
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
