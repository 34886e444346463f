"""What a tracking controller reads at one control instant: the (measured) frame state and the reference sample.

Both are small frozen dataclasses; plants (:mod:`smqtool.simulation.plants.base`)
return the same :class:`FrameState`, so a measurement and a plant state are
interchangeable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = ["FrameState", "ReferenceSample"]


@dataclass(frozen=True)
class FrameState:
    """Frame state in the layout of the reduced dynamics, Eq. (4).

    Attributes
    ----------
    x : ndarray, shape (3,)
        System CoM position x_c^w, F_W (NED) [m].
    R : ndarray, shape (3, 3)
        Frame attitude R_o (F_O -> F_W).
    v : ndarray, shape (3,)
        Velocity of the system CoM, F_O [m/s].
    w : ndarray, shape (3,)
        Frame angular velocity omega_o, F_O [rad/s].
    """

    x: FloatArray
    R: FloatArray
    v: FloatArray
    w: FloatArray


@dataclass(frozen=True)
class ReferenceSample:
    """The desired motion at one control instant (one row of :class:`~smqtool.control.reference.Reference`).

    Attributes
    ----------
    x, v, a : ndarray, shape (3,)
        Desired tracked-point position x_d^w and its first two derivatives, F_W [m, m/s, m/s^2].
    R : ndarray, shape (3, 3)
        Desired attitude R_d (F_D -> F_W).
    w, w_dot : ndarray, shape (3,)
        omega_d and its derivative, F_D [rad/s, rad/s^2] (Eq. (19)).
    F_e : ndarray, shape (6,), optional
        Expected external wrench (feed-forward), F_O at x_c [N, N m]; None for none.
    """

    x: FloatArray
    v: FloatArray
    a: FloatArray
    R: FloatArray
    w: FloatArray
    w_dot: FloatArray
    F_e: FloatArray | None = None
