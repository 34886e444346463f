"""Compiled (numba) evaluation of the SE(3) control law (20) for the simulation loop.

Same maths as :meth:`smqtool.control.se3.SE3Controller.__call__` (the readable
numpy version); a test checks that both agree to rounding on random states.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.control._vec3 import M3, V3, add, cross, dot, mat, mtm, mtv, mv, scale, sub, vec
from smqtool.control.records import ControllerData

FloatArray = NDArray[np.float64]

__all__ = ["desired_twist_t", "se3_control"]


@nb.njit(cache=True)
def desired_twist_t(Rt: M3, Rdt: M3, w: V3, de: V3, vd: FloatArray, ad: FloatArray, wd: FloatArray,
                    wdd: FloatArray) -> tuple[V3, V3, V3, V3]:  # fmt: skip
    """The desired twist along the actual attitude and its derivative, as tuples (both laws' first step).

    Parameters as :func:`smqtool.control.se3.desired_twist` (``Rt``, ``Rdt``: R and R_d as 9-tuples,
    :func:`smqtool.control._vec3.mat`; ``w``: omega, F_O [rad/s]; ``de``: d_e, F_O [m]).

    Returns
    -------
    v_d, v_d_dot, w_d, w_d_dot : 3-tuples
        Linear part of xi_d (of the tracked point's motion, at the CoM) and its derivative, F_O [m/s, m/s^2];
        desired rate and its derivative along the actual attitude, F_O [rad/s, rad/s^2].
    """
    A = mtm(Rt, Rdt)
    wdo = mv(A, vec(wd))
    wdo_dot = add(scale(-1.0, cross(w, wdo)), mv(A, vec(wdd)))
    vw = mtv(Rt, vec(vd))
    vw_dot = add(scale(-1.0, cross(w, vw)), mtv(Rt, vec(ad)))
    return add(cross(de, wdo), vw), add(cross(de, wdo_dot), vw_dot), wdo, wdo_dot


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
    c: ControllerData,
    Fe: FloatArray,
) -> tuple[FloatArray, float, float]:
    """U (6,), V [J] and k_v |e_xi|^2 [W]; state and reference as SE3Controller.__call__.

    ``c`` is the controller's record (:class:`~smqtool.control.records.ControllerData`: d_e, mbar, J,
    gravity, gains, eta the diagonal (3,) attitude weights). Works on tuples (:mod:`smqtool.control._vec3`):
    no small arrays, no BLAS calls.
    """
    d_e, mbar, J, g, kx, kr, kv, eta = c.d_e, c.mbar, c.J, c.g, c.k_x, c.k_r, c.k_v, c.eta
    Rt, Rdt, Jt = mat(R), mat(Rd), mat(J)
    v, w, de = (xi[0], xi[1], xi[2]), (xi[3], xi[4], xi[5]), vec(d_e)
    xid_v, xid_v_dot, wdo, wdo_dot = desired_twist_t(Rt, Rdt, w, de, vd, ad, wd, wdd)
    e_v = sub(v, xid_v)
    e_w = sub(w, wdo)
    # potential and one-form
    e_x = sub(add(vec(x), mv(Rt, de)), vec(xd))
    fx = scale(kx, mtv(Rt, e_x))
    E = mtm(Rdt, Rt)
    # 1/2 kr vee(eta E - E^T eta), eta diagonal: M1[i, j] = eta_i E_ij - E_ji eta_j
    m21 = eta[2] * E[7] - E[5] * eta[1]
    m12 = eta[1] * E[5] - E[7] * eta[2]
    m02 = eta[0] * E[2] - E[6] * eta[2]
    m20 = eta[2] * E[6] - E[2] * eta[0]
    m10 = eta[1] * E[3] - E[1] * eta[0]
    m01 = eta[0] * E[1] - E[3] * eta[1]
    fr = scale(0.25 * kr, (m21 - m12, m02 - m20, m10 - m01))
    grad_t = add(cross(de, fx), fr)
    Jw = mv(Jt, w)
    uf = sub(sub(add(scale(mbar, xid_v_dot), scale(mbar, cross(w, xid_v))), scale(kv, e_v)), fx)
    uf = sub(sub(uf, scale(mbar * g, (Rt[6], Rt[7], Rt[8]))), (Fe[0], Fe[1], Fe[2]))
    ut = sub(sub(sub(mv(Jt, wdo_dot), cross(Jw, wdo)), scale(kv, e_w)), grad_t)
    ut = sub(ut, (Fe[3], Fe[4], Fe[5]))
    U = np.empty(6)
    for i in range(3):
        U[i] = uf[i]
        U[3 + i] = ut[i]
    psi = eta[0] * (1.0 - E[0]) + eta[1] * (1.0 - E[4]) + eta[2] * (1.0 - E[8])
    V = 0.5 * kx * dot(e_x, e_x) + kr * 0.5 * psi + 0.5 * (mbar * dot(e_v, e_v) + dot(e_w, mv(Jt, e_w)))
    diss = kv * (dot(e_v, e_v) + dot(e_w, e_w))
    return U, float(V), float(diss)
