"""Allocation-free 3-vector and 3x3-matrix helpers for the hot simulation kernels (numba, inlined).

A vector is a tuple of 3 floats, a matrix a tuple of 9 floats in row-major
order. Tuples live in registers, so the integrator and the controller need no
small heap arrays (each costs about as much as the arithmetic it holds) and no
BLAS calls for 3x3 products. :func:`mat` and :func:`vec` read arrays into tuples.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from smqtool.geometry._nb import rodrigues_nb

__all__ = ["M3", "V3", "add", "axpy", "cross", "dot", "expm", "mat", "mm", "mtm", "mtv", "mv", "scale", "sub", "vec"]

V3 = tuple[float, float, float]
M3 = tuple[float, float, float, float, float, float, float, float, float]

_inline = nb.njit(cache=True)


@_inline
def vec(a: np.ndarray) -> V3:
    """Array (3,) -> vector."""
    return (a[0], a[1], a[2])


@_inline
def mat(A: np.ndarray) -> M3:
    """Array (3, 3) -> matrix (row-major)."""
    return (A[0, 0], A[0, 1], A[0, 2], A[1, 0], A[1, 1], A[1, 2], A[2, 0], A[2, 1], A[2, 2])


@_inline
def add(a: V3, b: V3) -> V3:
    """a + b."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@_inline
def sub(a: V3, b: V3) -> V3:
    """a - b."""
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@_inline
def scale(s: float, a: V3) -> V3:
    """s a."""
    return (s * a[0], s * a[1], s * a[2])


@_inline
def axpy(s: float, a: V3, b: V3) -> V3:
    """b + s a."""
    return (b[0] + s * a[0], b[1] + s * a[1], b[2] + s * a[2])


@_inline
def dot(a: V3, b: V3) -> float:
    """a . b."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@_inline
def cross(a: V3, b: V3) -> V3:
    """a x b."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@_inline
def mv(A: M3, a: V3) -> V3:
    """A a."""
    return (
        A[0] * a[0] + A[1] * a[1] + A[2] * a[2],
        A[3] * a[0] + A[4] * a[1] + A[5] * a[2],
        A[6] * a[0] + A[7] * a[1] + A[8] * a[2],
    )


@_inline
def mtv(A: M3, a: V3) -> V3:
    """A^T a."""
    return (
        A[0] * a[0] + A[3] * a[1] + A[6] * a[2],
        A[1] * a[0] + A[4] * a[1] + A[7] * a[2],
        A[2] * a[0] + A[5] * a[1] + A[8] * a[2],
    )


@_inline
def mm(A: M3, B: M3) -> M3:
    """A B."""
    return (
        A[0] * B[0] + A[1] * B[3] + A[2] * B[6],
        A[0] * B[1] + A[1] * B[4] + A[2] * B[7],
        A[0] * B[2] + A[1] * B[5] + A[2] * B[8],
        A[3] * B[0] + A[4] * B[3] + A[5] * B[6],
        A[3] * B[1] + A[4] * B[4] + A[5] * B[7],
        A[3] * B[2] + A[4] * B[5] + A[5] * B[8],
        A[6] * B[0] + A[7] * B[3] + A[8] * B[6],
        A[6] * B[1] + A[7] * B[4] + A[8] * B[7],
        A[6] * B[2] + A[7] * B[5] + A[8] * B[8],
    )


@_inline
def mtm(A: M3, B: M3) -> M3:
    """A^T B."""
    return mm((A[0], A[3], A[6], A[1], A[4], A[7], A[2], A[5], A[8]), B)


@_inline
def expm(w: V3) -> M3:
    """exp(S(w)) by Rodrigues' formula (coefficients: ``geometry._nb.rodrigues_nb``); w [rad]."""
    th2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    a, b = rodrigues_nb(th2)
    x, y, z = w
    # I + a S(w) + b S(w)^2, S(w)^2 = w w^T - |w|^2 I
    return (
        1.0 + b * (x * x - th2), -a * z + b * x * y, a * y + b * x * z,
        a * z + b * x * y, 1.0 + b * (y * y - th2), -a * x + b * y * z,
        -a * y + b * x * z, a * x + b * y * z, 1.0 + b * (z * z - th2),
    )  # fmt: skip
