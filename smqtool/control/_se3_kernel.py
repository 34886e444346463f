"""Compiled (numba) evaluation of the SE(3) control law (20) for the simulation loop.

Same maths as :meth:`smqtool.control.se3.SE3Controller.__call__` (the readable
numpy version); a test checks that both agree to rounding on random states.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.geometry._nb import cross_nb

FloatArray = NDArray[np.float64]

__all__ = ["se3_control"]


@nb.njit(cache=True)
def se3_control(
    x: FloatArray,
    R: FloatArray,
    xi: FloatArray,
    xd: FloatArray,
    vd: FloatArray,
    ad: FloatArray,
    Rd: FloatArray,
    wd: FloatArray,
    wdd: FloatArray,
    d_e: FloatArray,
    mbar: float,
    J: FloatArray,
    g: float,
    kx: float,
    kr: float,
    kv: float,
    eta: FloatArray,
    Fe: FloatArray,
) -> tuple[FloatArray, float, float]:
    """U (6,), V [J] and k_v |e_xi|^2 [W]; arguments as SE3Controller.__call__ (eta: diagonal (3,))."""
    v = xi[:3]
    w = xi[3:]
    A = R.T @ Rd
    wdo = A @ wd
    wdo_dot = -cross_nb(w, wdo) + A @ wdd
    vw = R.T @ vd
    vw_dot = -cross_nb(w, vw) + R.T @ ad
    xid_v = cross_nb(d_e, wdo) + vw
    xid_v_dot = cross_nb(d_e, wdo_dot) + vw_dot
    e_v = v - xid_v
    e_w = w - wdo
    # potential and one-form
    e_x = x + R @ d_e - xd
    fx = kx * (R.T @ e_x)
    E = Rd.T @ R
    # 1/2 kr vee(eta E - E^T eta), eta diagonal
    M1 = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            M1[i, j] = eta[i] * E[i, j] - E[j, i] * eta[j]
    fr = 0.25 * kr * np.array([M1[2, 1] - M1[1, 2], M1[0, 2] - M1[2, 0], M1[1, 0] - M1[0, 1]])
    grad_t = cross_nb(d_e, fx) + fr
    Jw = J @ w
    U = np.empty(6)
    U[:3] = mbar * xid_v_dot + mbar * cross_nb(w, xid_v) - kv * e_v - fx - mbar * g * R[2, :] - Fe[:3]
    U[3:] = J @ wdo_dot - cross_nb(Jw, wdo) - kv * e_w - grad_t - Fe[3:]
    psi = 0.0
    for i in range(3):
        psi += eta[i] * (1.0 - E[i, i])
    V = 0.5 * kx * (e_x @ e_x) + kr * 0.5 * psi + 0.5 * (mbar * (e_v @ e_v) + e_w @ (J @ e_w))
    diss = kv * (e_v @ e_v + e_w @ e_w)
    return U, float(V), float(diss)
