"""Optimal thrust allocation (9)-(12)."""

from smqtool.allocation.result import AllocationResult, constraint_violation
from smqtool.allocation.socp import SocpAllocator

__all__ = ["AllocationResult", "SocpAllocator", "constraint_violation"]
