"""Compiled (numba) step of the quadrotor bank; same maths as ``QuadrotorBank.step_reference``."""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.geometry._nb import cross_nb, expm_so3_nb

FloatArray = NDArray[np.float64]

__all__ = ["quad_bank_step"]


@nb.njit(cache=True)
def _ypr(y: float, p: float, r: float) -> FloatArray:
    cy, sy, cp, sp, cr, sr = np.cos(y), np.sin(y), np.cos(p), np.sin(p), np.cos(r), np.sin(r)
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = cy * cp, -sy * cr + cy * sp * sr, sy * sr + cy * sp * cr
    R[1, 0], R[1, 1], R[1, 2] = sy * cp, cy * cr + sy * sp * sr, -cy * sr + sy * sp * cr
    R[2, 0], R[2, 1], R[2, 2] = -sp, cp * sr, cp * cr
    return R


@nb.njit(cache=True)
def _wdot(
    Ri: FloatArray, wi: FloatArray, Rc: FloatArray, J: FloatArray, Jinv: FloatArray, wn: float, z: float
) -> FloatArray:
    E = Rc.T @ Ri - Ri.T @ Rc
    eR = 0.5 * np.array([E[2, 1], E[0, 2], E[1, 0]])
    # J w_dot + w x J w = tau, tau = -K_R e_R - K_w w + w x J w
    return Jinv @ (-(wn * wn) * (J @ eR) - 2.0 * z * wn * (J @ wi))


@nb.njit(cache=True)
def quad_bank_step(
    R: FloatArray,
    w: FloatArray,
    thrust: FloatArray,
    J: FloatArray,
    Jinv: FloatArray,
    Lcmd: FloatArray,
    Ro: FloatArray,
    lam_bar: FloatArray,
    p: FloatArray,
    phi: FloatArray,
    wn: float,
    z: float,
    lag: float,
    h: float,
) -> tuple[bool, FloatArray]:
    """Advance R (n,3,3), w (n,3), thrust (n,) in place; returns (saturated, joint-stop flags (n,))."""
    n = R.shape[0]
    sat = False
    stops = np.zeros(n)
    a = np.exp(-h / lag)
    for i in range(n):
        lc = np.sqrt(Lcmd[i] @ Lcmd[i])
        if lc > lam_bar[i] * (1 + 1e-9):
            sat = True
        Ri = R[i].copy()
        wi = w[i].copy()
        if lc > 1e-9:
            yaw = np.arctan2(Ri[1, 0], Ri[0, 0])
            cz, sz = np.cos(yaw), np.sin(yaw)
            Rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
            lh = Rz.T @ (Ro @ Lcmd[i]) / lc
            roll = -np.arcsin(min(1.0, max(-1.0, lh[1])))
            pitch = np.arctan2(lh[0], lh[2])
            Rc = _ypr(yaw, pitch, roll)
        else:
            Rc = Ri
        k1 = _wdot(Ri, wi, Rc, J[i], Jinv[i], wn, z)
        w2 = wi + 0.5 * h * k1
        k2 = _wdot(Ri @ expm_so3_nb(0.5 * h * wi), w2, Rc, J[i], Jinv[i], wn, z)
        w3 = wi + 0.5 * h * k2
        k3 = _wdot(Ri @ expm_so3_nb(0.5 * h * w2), w3, Rc, J[i], Jinv[i], wn, z)
        w4 = wi + h * k3
        k4 = _wdot(Ri @ expm_so3_nb(h * w3), w4, Rc, J[i], Jinv[i], wn, z)
        R[i] = Ri @ expm_so3_nb(h / 6.0 * (wi + 2 * w2 + 2 * w3 + w4))
        w[i] = wi + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        thrust[i] = a * thrust[i] + (1 - a) * min(lc, lam_bar[i])
        # joint stop
        b = Ro.T @ (R[i] @ np.array([0.0, 0.0, 1.0]))
        c = min(1.0, max(-1.0, b @ p[i]))
        ang = np.arccos(c)
        if ang > phi[i]:
            stops[i] = 1.0
            axis = cross_nb(b, p[i])
            na = np.sqrt(axis @ axis)
            if na > 1e-12:
                axis = axis / na
            else:
                axis = np.array([1.0, 0.0, 0.0])
            corr = Ro @ expm_so3_nb(axis * (ang - phi[i])) @ Ro.T
            R[i] = corr @ R[i]
            ai = R[i].T @ (Ro @ axis)
            out = w[i] @ ai
            if out < 0:
                w[i] = w[i] - out * ai
    return sat, stops
