"""Optimal thrust allocation (9)-(12): SOCP reference, reduced barrier method, S2Q closed form, batch API."""

from smqtool.allocation.batch import (
    SOLVERS,
    BatchAllocation,
    allocate,
    allocate_batch,
    choose_solver,
    make_allocator,
)
from smqtool.allocation.result import AllocationResult, constraint_violation
from smqtool.allocation.socp import SocpAllocator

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
