"""Compiled (numba) sensor of the closed loop: the measurement delay as a ring buffer of states, and the noise.

The same model as the readable reference (``smqtool.simulation.loop.python_loop``):
the controller at control step k sees the true state of integration step
``max(0, j - D)`` (j steps done so far, D = the delay in steps), with Gaussian
noise from twelve pre-drawn standard normals: position, attitude (a rotation
vector applied on the right, ``R exp(sigma n)``), velocity, rate, in that order.

A state is one row of 18 floats: x_c^w (3, F_W) [m], R_o (9, row-major),
v_c (3, F_O) [m/s], omega_o (3, F_O) [rad/s]. The ring buffer ``hist``
(D + 1, 18) holds the last D + 1 states; state i lives in row ``i % (D + 1)``.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.geometry._nb import copy_mat, expm_so3_nb

FloatArray = NDArray[np.float64]

__all__ = ["SensorNoise", "measure", "push_state", "unpack_state"]


class SensorNoise(NamedTuple):
    """The measurement noise: ``on`` (twelve normals are read per measurement), and the stds of the
    position [m], attitude (rotation vector) [rad], velocity [m/s] and rate [rad/s]."""

    on: bool
    position: float
    attitude: float
    velocity: float
    rate: float


@nb.njit(cache=True)
def push_state(hist: FloatArray, i: int, x: FloatArray, R: FloatArray, v: FloatArray, w: FloatArray) -> None:
    """Store the state of integration step i (x (3), R (3, 3), v (3), w (3)) in its ring-buffer row."""
    row = hist[i % hist.shape[0]]
    for a in range(3):
        row[a] = x[a]
        row[12 + a] = v[a]
        row[15 + a] = w[a]
        for b in range(3):
            row[3 + 3 * a + b] = R[a, b]


@nb.njit(cache=True)
def unpack_state(row: FloatArray, x: FloatArray, R: FloatArray, v: FloatArray, w: FloatArray) -> None:
    """Copy a state row (18,) into x (3), R (3, 3), v (3), w (3)."""
    for a in range(3):
        x[a] = row[a]
        v[a] = row[12 + a]
        w[a] = row[15 + a]
        for b in range(3):
            R[a, b] = row[3 + 3 * a + b]


@nb.njit(cache=True)
def measure(
    hist: FloatArray,
    j: int,
    noise: SensorNoise,
    normals: FloatArray,
    at: int,
    x: FloatArray,
    R: FloatArray,
    v: FloatArray,
    w: FloatArray,
) -> int:
    """The measurement after j integration steps, in place; returns the next unread index of ``normals``.

    Parameters
    ----------
    hist : ndarray, shape (D + 1, 18)
        Ring buffer (module docstring); with D = 0 its one row is unused and x, R, v, w
        must already hold the true state.
    j : int
        Integration steps done.
    noise : SensorNoise
        The noise stds; twelve normals are read when ``noise.on``.
    normals : ndarray, shape (k,)
        Pre-drawn standard normals.
    at : int
        Index of the next unread normal.
    x, R, v, w : ndarray
        Output: the measured state (F_W position, attitude, F_O velocities).
    """
    D = hist.shape[0] - 1
    if D > 0:
        unpack_state(hist[max(0, j - D) % (D + 1)], x, R, v, w)
    if not noise.on:
        return at
    rv = np.empty(3)
    for a in range(3):
        x[a] = x[a] + noise.position * normals[at + a]
        rv[a] = noise.attitude * normals[at + 3 + a]
        v[a] = v[a] + noise.velocity * normals[at + 6 + a]
        w[a] = w[a] + noise.rate * normals[at + 9 + a]
    # the matrix product as numpy's (same BLAS call): the reference loop's rounding, not just its maths
    copy_mat(R, R @ expm_so3_nb(rv))
    return at + 12
