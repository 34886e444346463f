"""Optimal thrust allocation (9)-(12): SOCP reference, reduced barrier method, S2Q closed form, batch API.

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
from smqtool.allocation.result import AllocationResult, constraint_violation

__all__ = [
    "SOLVERS",
    "AllocationResult",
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
        from smqtool.allocation.socp import SocpAllocator

        return SocpAllocator
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
