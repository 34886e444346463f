"""Compiled (numba) step of the quadrotor bank; same maths as ``QuadrotorBank.step_reference``."""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.control._vec3 import M3, V3, add, axpy, cross, dot, expm, mat, mm, mtm, mtv, mv, scale, sub, vec

FloatArray = NDArray[np.float64]

__all__ = ["quad_bank_step"]


@nb.njit(cache=True)
def _ypr(y: float, p: float, r: float) -> M3:
    cy, sy, cp, sp, cr, sr = np.cos(y), np.sin(y), np.cos(p), np.sin(p), np.cos(r), np.sin(r)
    return (
        cy * cp, -sy * cr + cy * sp * sr, sy * sr + cy * sp * cr,
        sy * cp, cy * cr + sy * sp * sr, -cy * sr + sy * sp * cr,
        -sp, cp * sr, cp * cr,
    )  # fmt: skip


@nb.njit(cache=True)
def _wdot(Ri: M3, wi: V3, Rc: M3, J: M3, Jinv: M3, wn: float, z: float) -> V3:
    E = sub9(mtm(Rc, Ri), mtm(Ri, Rc))
    eR = scale(0.5, (E[7], E[2], E[3]))
    # J w_dot + w x J w = tau, tau = -K_R e_R - K_w w + w x J w
    return mv(Jinv, sub(scale(-(wn * wn), mv(J, eR)), scale(2.0 * z * wn, mv(J, wi))))


@nb.njit(cache=True)
def sub9(A: M3, B: M3) -> M3:
    """A - B for 3x3 tuples."""
    return (A[0] - B[0], A[1] - B[1], A[2] - B[2], A[3] - B[3], A[4] - B[4], A[5] - B[5], A[6] - B[6],
            A[7] - B[7], A[8] - B[8])  # fmt: skip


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
    """Advance R (n,3,3), w (n,3), thrust (n,) in place; returns (saturated, joint-stop flags (n,)).

    About 65 lines long: the attitude command, the RK4 stages, the lag and the stop of one
    quadrotor share its tuples (:mod:`smqtool.control._vec3`; no small arrays, no BLAS calls).
    """
    n = R.shape[0]
    sat = False
    stops = np.zeros(n)
    a = np.exp(-h / lag)
    Rot = mat(Ro)
    for i in range(n):
        Li = vec(Lcmd[i])
        lc = np.sqrt(dot(Li, Li))
        if lc > lam_bar[i] * (1 + 1e-9):
            sat = True
        Ri = mat(R[i])
        wi = vec(w[i])
        Ji, Jii = mat(J[i]), mat(Jinv[i])
        if lc > 1e-9:
            yaw = np.arctan2(Ri[3], Ri[0])
            cz, sz = np.cos(yaw), np.sin(yaw)
            RL = mv(Rot, Li)
            lh = ((cz * RL[0] + sz * RL[1]) / lc, (-sz * RL[0] + cz * RL[1]) / lc, RL[2] / lc)  # Rz^T Ro L / |L|
            roll = -np.arcsin(min(1.0, max(-1.0, lh[1])))
            pitch = np.arctan2(lh[0], lh[2])
            Rc = _ypr(yaw, pitch, roll)
        else:
            Rc = Ri
        k1 = _wdot(Ri, wi, Rc, Ji, Jii, wn, z)
        w2 = axpy(0.5 * h, k1, wi)
        k2 = _wdot(mm(Ri, expm(scale(0.5 * h, wi))), w2, Rc, Ji, Jii, wn, z)
        w3 = axpy(0.5 * h, k2, wi)
        k3 = _wdot(mm(Ri, expm(scale(0.5 * h, w2))), w3, Rc, Ji, Jii, wn, z)
        w4 = axpy(h, k3, wi)
        k4 = _wdot(mm(Ri, expm(scale(h, w3))), w4, Rc, Ji, Jii, wn, z)
        Rn = mm(Ri, expm(scale(h / 6.0, add(add(add(wi, scale(2.0, w2)), scale(2.0, w3)), w4))))
        wnew = axpy(h / 6.0, add(add(add(k1, scale(2.0, k2)), scale(2.0, k3)), k4), wi)
        thrust[i] = a * thrust[i] + (1 - a) * min(lc, lam_bar[i])
        # joint stop
        pi = vec(p[i])
        b = mtv(Rot, (Rn[2], Rn[5], Rn[8]))
        ang = np.arccos(min(1.0, max(-1.0, dot(b, pi))))
        if ang > phi[i]:
            stops[i] = 1.0
            axis = cross(b, pi)
            na = np.sqrt(dot(axis, axis))
            axis = (axis[0] / na, axis[1] / na, axis[2] / na) if na > 1e-12 else (1.0, 0.0, 0.0)
            Rn = mm(mm(mm(Rot, expm(scale(ang - phi[i], axis))), _t(Rot)), Rn)
            ai = mtv(Rn, mv(Rot, axis))
            out = dot(wnew, ai)
            if out < 0:
                wnew = axpy(-out, ai, wnew)
        for r in range(3):
            w[i, r] = wnew[r]
            for c in range(3):
                R[i, r, c] = Rn[3 * r + c]
    return sat, stops


@nb.njit(cache=True)
def _t(A: M3) -> M3:
    """A^T for a 3x3 tuple."""
    return (A[0], A[3], A[6], A[1], A[4], A[7], A[2], A[5], A[8])
