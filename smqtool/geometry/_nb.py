"""Compiled (numba) small-vector SO(3) helpers shared by the simulation and control kernels."""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.geometry.so3 import rodrigues_coefficients

FloatArray = NDArray[np.float64]

__all__ = ["copy_mat", "copy_vec", "expm_so3_nb", "rodrigues_nb"]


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


#: Rodrigues' coefficients (:func:`smqtool.geometry.so3.rodrigues_coefficients`), compiled.
rodrigues_nb = nb.njit(cache=True, inline="always")(rodrigues_coefficients)


@nb.njit(cache=True)
def expm_so3_nb(w: FloatArray) -> FloatArray:
    """Rodrigues' formula (:func:`rodrigues_nb`), safe at small angles; w shape (3,) [rad] -> (3, 3)."""
    a, b = rodrigues_nb(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    W = np.zeros((3, 3))
    W[0, 1], W[0, 2], W[1, 0], W[1, 2], W[2, 0], W[2, 1] = -w[2], w[1], w[2], -w[0], -w[1], w[0]
    return np.eye(3) + a * W + b * (W @ W)
