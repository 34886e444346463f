"""The controller record the compiled closed loop passes to its control law.

Built by :meth:`SE3Controller.kernel_data <smqtool.control.se3.SE3Controller.kernel_data>` and
:meth:`S2QController.kernel_data <smqtool.control.s2q.S2QController.kernel_data>`, read by the
control step of :mod:`smqtool.simulation.kernels.step_variants` (numba reads a
:class:`typing.NamedTuple`'s attributes as it reads a tuple's items).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from smqtool.control.se3 import Gains
    from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["LAW_S2Q", "LAW_SE3", "ControllerData", "S2QMatrices", "controller_data"]

#: Control-law kinds (:attr:`ControllerData.kind`): SE(3), Eq. (20); S2Q, Eq. (37).
LAW_SE3, LAW_S2Q = 0, 1

#: The S2Q law's matrices (:meth:`~smqtool.control.s2q.S2QController.packed`); zeros for the SE(3) law.
S2QMatrices = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


class ControllerData(NamedTuple):
    """One controller's kernel data (contiguous float64 arrays).

    Attributes
    ----------
    kind : int
        ``LAW_SE3`` or ``LAW_S2Q``.
    d_e : ndarray, shape (3,)
        Tool point from the system CoM, F_O [m].
    mbar : float
        Model mass [kg].
    J : ndarray, shape (3, 3)
        Model locked inertia, F_O [kg m^2].
    g : float
        Gravity [m/s^2].
    k_x, k_r, k_v : float
        Position, attitude and velocity gains.
    eta : ndarray, shape (3,)
        The SE(3) law's attitude weights.
    mats : tuple of 7 ndarray
        :data:`S2QMatrices`.
    """

    kind: int
    d_e: FloatArray
    mbar: float
    J: FloatArray
    g: float
    k_x: float
    k_r: float
    k_v: float
    eta: FloatArray
    mats: S2QMatrices


def controller_data(
    kind: int, platform: Platform, gains: Gains, d_e: FloatArray, mats: S2QMatrices | None = None
) -> ControllerData:
    """The record of a law of ``kind`` on the model ``platform`` (mats: the S2Q law's; zeros by default)."""
    if mats is None:
        mats = (np.zeros((6, 5)), np.zeros((6, 5)), np.zeros((6, 5)), np.zeros((5, 5)), np.zeros(6), np.zeros(6),
                np.zeros(3))  # fmt: skip
    return ControllerData(kind, np.ascontiguousarray(d_e, dtype=np.float64), float(platform.mbar),
                          np.ascontiguousarray(platform.Jbar, dtype=np.float64), float(platform.gravity),
                          float(gains.k_x), float(gains.k_r), float(gains.k_v),
                          np.ascontiguousarray(gains.eta, dtype=np.float64), mats)  # fmt: skip
