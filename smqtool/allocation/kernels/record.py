"""The allocator record the compiled closed loop passes to its allocator kernel.

Built by each allocator's ``kernel_data()`` (:meth:`~smqtool.allocation.dual.DualAllocator.kernel_data`,
:meth:`~smqtool.allocation.closed_form.ClosedFormAllocator.kernel_data`; the others have no kernel
there, :func:`no_kernel`) and read by the control step of
:mod:`smqtool.simulation.kernels.step_variants`. A :class:`typing.NamedTuple`: numba compiles its
attribute reads like a tuple's.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = ["ALLOC_CLOSED_FORM", "ALLOC_DUAL", "ALLOC_PYTHON", "AllocatorData", "no_kernel"]

#: Allocator kinds (:attr:`AllocatorData.kind`): no kernel (Python solves), the dual, the closed form.
ALLOC_PYTHON, ALLOC_DUAL, ALLOC_CLOSED_FORM = 0, 1, 2

_Z = np.zeros(1)
_Z2 = np.zeros((1, 1))


class AllocatorData(NamedTuple):
    """One allocator's kernel data (contiguous float64 arrays; dummies where a kind has none).

    Attributes
    ----------
    kind : int
        ``ALLOC_PYTHON`` (every command goes to the allocator's ``solve``), ``ALLOC_DUAL`` or
        ``ALLOC_CLOSED_FORM``.
    D : ndarray
        The dual's packed platform data (:func:`~smqtool.allocation.kernels.dual.dual_one`).
    n : int
        Number of quadrotors.
    tol, cert_tol : float
        The dual's residual and certificate tolerances.
    warm : bool
        The dual warm-starts (False: cold starts, as ``DualAllocator.solve``; a run-time flag, not a
        constant, so that numba compiles the dual's kernel once, for ``bool``).
    geo, lim : ndarray, 2-D
        The closed form's geometry and limit rows (:func:`~smqtool.allocation.kernels.closed_form.cf_one`).
    ell : float
        The closed form's bar length [m].
    width : int
        Length of the kernel's output row (allocate it with ``np.empty(width)``).
    """

    kind: int
    D: FloatArray
    n: int
    tol: float
    cert_tol: float
    warm: bool
    geo: FloatArray
    lim: FloatArray
    ell: float
    width: int


def no_kernel(n: int) -> AllocatorData:
    """The record of an allocator without a kernel in the compiled loop (``barrier``, ``socp``), n quadrotors."""
    return AllocatorData(ALLOC_PYTHON, _Z, n, 0.0, 0.0, False, _Z2, _Z2, 0.0, 9 * n + 5)


def dual_data(D: FloatArray, n: int, tol: float, cert_tol: float, width: int) -> AllocatorData:
    """The dual allocator's record (cold starts)."""
    return AllocatorData(ALLOC_DUAL, D, n, tol, cert_tol, False, _Z2, _Z2, 0.0, width)


def closed_form_data(n: int, geo: FloatArray, lim: FloatArray, ell: float, width: int) -> AllocatorData:
    """The S2Q closed form's record."""
    return AllocatorData(ALLOC_CLOSED_FORM, _Z, n, 0.0, 0.0, False, geo, lim, ell, width)
