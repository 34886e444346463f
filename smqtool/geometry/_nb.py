"""Compiled (numba) small-vector SO(3) helpers shared by the simulation and control kernels."""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = ["copy_mat", "copy_vec", "cross_nb", "expm_so3_nb"]


@nb.njit(cache=True)
def copy_vec(dst: FloatArray, src: FloatArray) -> None:
    """dst[:] = src for vectors of one length, as a loop.

    An array-to-array assignment (``dst[:] = src``) makes numba compile its broadcasting
    code and the formatting of its error message, seconds of the first run's compile time;
    this loop is the same copy without them.
    """
    for i in range(src.shape[0]):
        dst[i] = src[i]


@nb.njit(cache=True)
def copy_mat(dst: FloatArray, src: FloatArray) -> None:
    """dst[:, :] = src for matrices of one shape, as a loop (see :func:`copy_vec`)."""
    for i in range(src.shape[0]):
        for j in range(src.shape[1]):
            dst[i, j] = src[i, j]


@nb.njit(cache=True)
def cross_nb(a: FloatArray, b: FloatArray) -> FloatArray:
    """a x b for 3-vectors."""
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@nb.njit(cache=True)
def expm_so3_nb(w: FloatArray) -> FloatArray:
    """Rodrigues' formula, safe at small angles; w shape (3,) [rad] -> (3, 3)."""
    th2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    if th2 < 1e-12:
        a = 1.0 - th2 / 6.0
        b = 0.5 - th2 / 24.0
    else:
        th = np.sqrt(th2)
        a = np.sin(th) / th
        b = (1.0 - np.cos(th)) / th2
    W = np.zeros((3, 3))
    W[0, 1], W[0, 2], W[1, 0], W[1, 2], W[2, 0], W[2, 1] = -w[2], w[1], w[2], -w[0], -w[1], w[0]
    return np.eye(3) + a * W + b * (W @ W)
