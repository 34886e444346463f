"""Passive decomposition of a rank-5 platform's dynamics (Section V-A, Eqs. (31)-(34)).

``xi = Delta nu``, ``U = Omega^T u`` with ``Delta_u = [S(d_1) d_n; d_n - d_1]`` (Eq. (32),
d_1 and d_n the end points of the line all attachment points lie on) spanning
null(B^T), ``Omega_a^T`` an orthonormal basis of range(B),
``Delta_a = M^-1 Omega_a^T (Omega_a M^-1 Omega_a^T)^-1`` and
``Omega_u^T = M Delta_u (Delta_u^T M Delta_u)^-1``. Used by the S2Q controller
(37) and by certification, which keeps only the actuated part of U_d.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["PassiveDecomposition"]


class PassiveDecomposition:
    """The constant matrices of Eq. (31) for a rank-5 platform with two attachment points.

    Attributes
    ----------
    Delta_a : ndarray, shape (6, 5)
    Delta_u : ndarray, shape (6, 1)
    Omega_a : ndarray, shape (5, 6)
    Omega_u : ndarray, shape (1, 6)
    M_a : ndarray, shape (5, 5)
        Delta_a^T M Delta_a.
    M_u : float
        Delta_u^T M Delta_u.
    """

    def __init__(self, platform: Platform) -> None:
        d1, d2 = platform.d[0], platform.d[-1]
        M = platform.M
        Minv = np.linalg.inv(M)
        Du = np.concatenate([np.cross(d1, d2), d2 - d1])[:, None]
        Ub, s, _ = np.linalg.svd(platform.B)
        OaT = Ub[:, :5]
        self.Omega_a = OaT.T
        self.Delta_a = Minv @ OaT @ np.linalg.inv(self.Omega_a @ Minv @ OaT)
        self.Delta_u = Du
        self.Omega_u = ((M @ Du) / (Du.T @ M @ Du).item()).T
        self.M_a = self.Delta_a.T @ M @ self.Delta_a
        self.M_u = (Du.T @ M @ Du).item()
        self.r_e = (d2 - d1) / np.linalg.norm(d2 - d1)

    def actuated_part(self, U: FloatArray) -> FloatArray:
        """``Omega_a^T Delta_a^T U``: the wrench with its unactuated component removed, shape like U.

        ``U = Omega_a^T Delta_a^T U + Omega_u^T Delta_u^T U`` (since ``Omega Delta = I``); the
        first part lies in range(B). It is what the control law (37) commands at zero
        tracking error, with the roll about the bar left to its internal dynamics.
        """
        P = self.Omega_a.T @ self.Delta_a.T
        return np.asarray(np.asarray(U, dtype=float) @ P.T, dtype=float)
