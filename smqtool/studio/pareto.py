"""Pareto filter (non-dominated rows) for minimisation objectives, with a relative tie tolerance.

Two objective values a and b are **equal** when ``a == b`` (also both +inf) or,
both finite, ``|a - b| <= RTOL * max(|a|, |b|)`` with ``RTOL = 1e-9``: figures
computed by floating-point solvers agree to about 15 digits on one machine and
may differ in the last digits on another, and such noise must not decide the
front. Row a dominates row b when, in every objective, a is better than b or
equal to it, and in at least one a is better (smaller and not equal). Equal
rows do not dominate each other, so ties are all kept; :func:`front_order`
sorts the front lexicographically in the objectives (equal values compare as
equal) and breaks full ties by the lowest candidate index.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.errors import ArgumentError

__all__ = ["RTOL", "front_order", "pareto_mask"]

#: Relative tolerance under which two objective values are equal.
RTOL = 1.0e-9


def _close(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.bool_]:
    finite = np.isfinite(a) & np.isfinite(b)
    with np.errstate(invalid="ignore"):
        near = np.abs(a - b) <= RTOL * np.maximum(np.abs(a), np.abs(b))
    return (a == b) | (finite & near)


def pareto_mask(F: ArrayLike, block: int = 256) -> NDArray[np.bool_]:
    """Which rows of F are non-dominated (every objective minimised; module docstring for the tolerance).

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
        A = F[None, :, :]
        eq = _close(np.broadcast_to(A, (B.shape[0],) + F.shape), B[:, None, :])  # eq[b, a, j]
        better = (A < B[:, None, :]) & ~eq
        le = np.all(better | eq, axis=2)  # a is nowhere worse than b
        lt = np.any(better, axis=2)
        keep[i0 : i0 + block] = ~np.any(le & lt, axis=1)
    return keep


def front_order(F: ArrayLike, index: Sequence[int]) -> list[int]:
    """``index`` sorted lexicographically by the rows of F (equal values within RTOL tie; then lowest index).

    Parameters
    ----------
    F : array_like, shape (m, k)
        Objective values of the front's rows (minimised).
    index : sequence of int, length m
        Their candidate indices.
    """
    F = np.asarray(F, dtype=float)

    def cmp(i: int, j: int) -> int:
        for a, b in zip(F[i], F[j], strict=True):
            if not _close(np.array(a), np.array(b)):
                return -1 if a < b else 1
        return (index[i] > index[j]) - (index[i] < index[j])

    return [index[i] for i in sorted(range(len(index)), key=functools.cmp_to_key(cmp))]
