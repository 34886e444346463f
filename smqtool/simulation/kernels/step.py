"""Compiled (numba) helpers of the control step the compiled loops share: the allocation row and the step's status.

The control step itself (measure, control, allocate) is :mod:`smqtool.simulation.kernels.step_variants`,
specialised by controller and allocator kind. Its result is the allocator's status code: only
OPTIMAL is final; :data:`NOT_FINITE` (a non-finite command, or an allocator without a kernel)
and every other status go back to Python.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.kernels.core import OPTIMAL
from smqtool.allocation.kernels.layout import count_at, flags_at

FloatArray = NDArray[np.float64]

__all__ = ["NOT_FINITE", "OPTIMAL", "row_lambda", "row_saturated"]

#: Status of a step whose command is not finite or whose allocator has no kernel (Python decides).
NOT_FINITE = -1


@nb.njit(cache=True)
def row_lambda(row: FloatArray, Lam: FloatArray) -> None:
    """Copy the thrust vectors of an allocation row (its first 3n entries) into ``Lam``, shape (n, 3), F_O [N].

    A loop rather than ``Lam[:, :] = row[:3 * n].reshape(n, 3)``, which makes numba compile its
    broadcasting setitem (see :func:`smqtool.geometry._nb.copy_vec`).
    """
    for i in range(Lam.shape[0]):
        for a in range(3):
            Lam[i, a] = row[3 * i + a]


@nb.njit(cache=True)
def row_saturated(row: FloatArray, n: int) -> bool:
    """Whether an OPTIMAL allocation row has an active limit (``bool(AllocationResult.active)``)."""
    if row[count_at(n)] == 0.0:
        return False
    f = flags_at(n)
    for i in range(2 * n):
        if row[f + i] != 0.0:
            return True
    return False
