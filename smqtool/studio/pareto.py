"""Pareto filter (non-dominated rows) for minimisation objectives.

Row a dominates row b when a <= b in every objective and a < b in at least
one. Equal rows do not dominate each other, so ties are all kept.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.errors import ArgumentError

__all__ = ["pareto_mask"]


def pareto_mask(F: ArrayLike, block: int = 256) -> NDArray[np.bool_]:
    """Which rows of F are non-dominated (every objective minimised).

    Parameters
    ----------
    F : array_like, shape (m, k)
        Objective values (finite or +inf; a maximised objective enters negated).
    block : int
        Rows compared at once (memory ``block * m * k``).

    Returns
    -------
    ndarray of bool, shape (m,)
    """
    F = np.asarray(F, dtype=float)
    if F.ndim != 2:
        raise ArgumentError("F", f"must be 2-D (m, k), got shape {F.shape}")
    m = F.shape[0]
    keep = np.ones(m, dtype=bool)
    for i0 in range(0, m, block):
        B = F[i0 : i0 + block]  # candidates b, (blk, k)
        le = np.all(F[None, :, :] <= B[:, None, :], axis=2)  # le[b, a]: a <= b everywhere
        lt = np.any(F[None, :, :] < B[:, None, :], axis=2)
        keep[i0 : i0 + block] = ~np.any(le & lt, axis=1)
    return keep
