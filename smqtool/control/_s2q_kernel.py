"""Compiled (numba) evaluation of the S2Q control law (37) for the simulation loop.

Same maths as :meth:`smqtool.control.s2q.S2QController.__call__` (the readable
numpy version); a test checks that both agree to rounding on random states.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.control._se3_kernel import desired_twist_t
from smqtool.control._vec3 import V3, add, cross, dot, mat, mtv, mv, scale, sub, vec
from smqtool.control.records import ControllerData

FloatArray = NDArray[np.float64]

__all__ = ["s2q_control"]


@nb.njit(cache=True)
def s2q_control(
    x: FloatArray,
    R: FloatArray,
    xi: FloatArray,
    xd: FloatArray,
    vd: FloatArray,
    ad: FloatArray,
    Rd: FloatArray,
    wd: FloatArray,
    wdd: FloatArray,
    ctrl: ControllerData,
    Fe: FloatArray,
) -> tuple[FloatArray, float, float]:
    """U (6,), V [J] and k_v |e_a|^2 [W] of Eq. (37); state and reference as S2QController.__call__.

    ``ctrl`` is the controller's record (:class:`~smqtool.control.records.ControllerData`); its ``mats``
    (from :meth:`smqtool.control.s2q.S2QController.packed`) holds the decomposition's
    constant matrices (contiguous, F_O): Omega_a^T (6, 5), Delta_a (6, 5), S_bar Delta_a (6, 5),
    M_a (5, 5), Omega_u (6,), Delta_u (6,), r_e (3,).
    """
    d_e, mbar, J, g, kx, kr, kv = ctrl.d_e, ctrl.mbar, ctrl.J, ctrl.g, ctrl.k_x, ctrl.k_r, ctrl.k_v
    OaT, Da, SbDa, Ma, Ou, Du, r_e = ctrl.mats
    Rt, Rdt, Jt = mat(R), mat(Rd), mat(J)
    w, de = (xi[3], xi[4], xi[5]), vec(d_e)
    v_d, v_d_dot, wdo, wdo_dot = desired_twist_t(Rt, Rdt, w, de, vd, ad, wd, wdd)  # se3.desired_twist
    xi_d = _six(v_d, wdo)
    xi_d_dot = _six(v_d_dot, wdo_dot)
    nu_a = _mtv(OaT, xi)
    nu_u = _dot(Ou, xi)
    nu_ad = _mtv(OaT, xi_d)
    nu_ad_dot = _mtv(OaT, xi_d_dot)
    # C(w) = blkdiag(S(mbar w), -S(J w)) applied to the columns of Delta_a and Delta_u
    mw, Jw = scale(mbar, w), mv(Jt, w)
    CDa = np.empty((6, 5))
    for c in range(5):
        CDa[:, c] = _six(
            cross(mw, (Da[0, c], Da[1, c], Da[2, c])), scale(-1.0, cross(Jw, (Da[3, c], Da[4, c], Da[5, c])))
        )
    CDu = _six(cross(mw, (Du[0], Du[1], Du[2])), scale(-1.0, cross(Jw, (Du[3], Du[4], Du[5]))))
    G = _six(scale(-mbar * g, (Rt[6], Rt[7], Rt[8])), (0.0, 0.0, 0.0))
    e_x = sub(add(vec(x), mv(Rt, de)), vec(xd))
    r_d = mv(Rdt, vec(r_e))
    q = _six(scale(kx, mtv(Rt, e_x)), scale(kr, mtv(Rt, r_d)))
    grad = _mtv(SbDa, q)
    DaG, DaF, Cau, Mnd = _mtv(Da, G), _mtv(Da, Fe), _mtv(Da, CDu), _mv(Ma, nu_ad_dot)
    u_a = np.empty(5)
    e_a = nu_a - nu_ad
    for r in range(5):
        ca = 0.0
        for c in range(5):
            acc = 0.0
            for i in range(6):
                acc += Da[i, r] * CDa[i, c]
            ca += acc * nu_ad[c]
        u_a[r] = Cau[r] * nu_u + DaG[r] + Mnd[r] + ca - kv * e_a[r] - grad[r] - DaF[r]
    U = _mv(OaT, u_a)
    Re = mv(Rt, vec(r_e))
    V = 0.5 * kx * dot(e_x, e_x) + kr * (1.0 - dot(r_d, Re)) + 0.5 * _dot(e_a, _mv(Ma, e_a))
    diss = kv * _dot(e_a, e_a)
    return U, float(V), float(diss)


@nb.njit(cache=True)
def _six(a: V3, b: V3) -> FloatArray:
    """[a; b], shape (6,)."""
    out = np.empty(6)
    for i in range(3):
        out[i] = a[i]
        out[3 + i] = b[i]
    return out


@nb.njit(cache=True)
def _dot(a: FloatArray, b: FloatArray) -> float:
    """a . b for 1-D arrays (explicit loop: no BLAS call)."""
    acc = 0.0
    for i in range(a.shape[0]):
        acc += a[i] * b[i]
    return acc


@nb.njit(cache=True)
def _mv(A: FloatArray, x: FloatArray) -> FloatArray:
    """A x for a small matrix A (r, c) (explicit loops: no BLAS call)."""
    out = np.empty(A.shape[0])
    for r in range(A.shape[0]):
        acc = 0.0
        for c in range(A.shape[1]):
            acc += A[r, c] * x[c]
        out[r] = acc
    return out


@nb.njit(cache=True)
def _mtv(A: FloatArray, x: FloatArray) -> FloatArray:
    """A^T x for a small matrix A (r, c) (explicit loops: no BLAS call)."""
    out = np.empty(A.shape[1])
    for c in range(A.shape[1]):
        acc = 0.0
        for r in range(A.shape[0]):
            acc += A[r, c] * x[r]
        out[c] = acc
    return out
