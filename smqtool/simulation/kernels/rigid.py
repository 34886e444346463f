"""The ``rigid`` plant: reduced 6-DOF dynamics (4) integrated on SO(3) (RKMK4), compiled with numba.

State: CoM position x_c^w [m] (F_W), attitude R_o, body velocities v_c [m/s] and
omega_o [rad/s] (F_O). Over one step the control wrench U = -B Lambda (F_O) is
held (zero-order hold); an external force may be given in F_W (it turns with
R_o inside the step) or in F_O, with an arm from the CoM (F_O).

The attitude is advanced with Runge-Kutta-Munthe-Kaas of order 4:
``R_{k+1} = R_k exp(theta)``, the stages using the inverse right Jacobian
``theta_dot = w + 1/2 theta x w + 1/12 theta x (theta x w)``, so R stays on
SO(3) to rounding at every step (no drift, no re-orthonormalisation).
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.control._vec3 import M3, V3, add, axpy, cross, expm, mat, mm, mtv, mv, scale, sub, vec

FloatArray = NDArray[np.float64]

__all__ = ["rigid_step"]


@nb.njit(cache=True)
def _rhs(
    R: M3, v: V3, w: V3, m: float, J: M3, Jinv: M3, g: float, uf: V3, ut: V3, fw: V3, fb: V3, tb: V3, arm: V3
) -> tuple[V3, V3, V3]:
    """(x_dot, v_dot, w_dot) of Eq. (4): M xi_dot + C xi + G = U + F_e (vectors and matrices as tuples)."""
    fe = add(mtv(R, fw), fb)
    te = add(tb, cross(arm, fe))
    xd = mv(R, v)
    # v_dot = (u_f + f_e)/m - w x v + g R^T e3
    a = add(uf, fe)
    vd = add(sub((a[0] / m, a[1] / m, a[2] / m), cross(w, v)), scale(g, (R[6], R[7], R[8])))
    wd = mv(Jinv, add(add(ut, te), cross(mv(J, w), w)))
    return xd, vd, wd


@nb.njit(cache=True)
def _dexpinv(th: V3, w: V3) -> V3:
    c1 = cross(th, w)
    c2 = cross(th, c1)
    return add(add(w, scale(0.5, c1)), (c2[0] / 12.0, c2[1] / 12.0, c2[2] / 12.0))


@nb.njit(cache=True)
def rigid_step(
    x: FloatArray,
    R: FloatArray,
    v: FloatArray,
    w: FloatArray,
    h: float,
    m: float,
    J: FloatArray,
    Jinv: FloatArray,
    g: float,
    U: FloatArray,
    f_world: FloatArray,
    f_body: FloatArray,
    tau_body: FloatArray,
    arm: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """One RKMK4 step of length h [s]; returns the new (x, R, v, w) (arrays as given, new objects).

    x (3,) F_W [m], R (3, 3), v, w (3,) F_O [m/s, rad/s]; m [kg], J, Jinv (3, 3) F_O [kg m^2];
    g [m/s^2]; U (6,) F_O at x_c [N, N m]; the external force in F_W and/or F_O [N], a body
    torque [N m] and the force's arm from the CoM (F_O) [m]. The stages work on tuples
    (:mod:`smqtool.control._vec3`): no small arrays, no BLAS calls.
    """
    x1, v1, w1, R1 = vec(x), vec(v), vec(w), mat(R)
    Jt, Jit, uf, ut = mat(J), mat(Jinv), (U[0], U[1], U[2]), (U[3], U[4], U[5])
    fw, fb, tb, ar = vec(f_world), vec(f_body), vec(tau_body), vec(arm)
    xd1, vd1, wd1 = _rhs(R1, v1, w1, m, Jt, Jit, g, uf, ut, fw, fb, tb, ar)
    k1 = w1  # dexpinv(0, w) = w
    th = scale(0.5 * h, k1)
    w2 = axpy(0.5 * h, wd1, w1)
    v2 = axpy(0.5 * h, vd1, v1)
    R2 = mm(R1, expm(th))
    xd2, vd2, wd2 = _rhs(R2, v2, w2, m, Jt, Jit, g, uf, ut, fw, fb, tb, ar)
    k2 = _dexpinv(th, w2)
    th = scale(0.5 * h, k2)
    w3 = axpy(0.5 * h, wd2, w1)
    v3 = axpy(0.5 * h, vd2, v1)
    R3 = mm(R1, expm(th))
    xd3, vd3, wd3 = _rhs(R3, v3, w3, m, Jt, Jit, g, uf, ut, fw, fb, tb, ar)
    k3 = _dexpinv(th, w3)
    th = scale(h, k3)
    w4 = axpy(h, wd3, w1)
    v4 = axpy(h, vd3, v1)
    R4 = mm(R1, expm(th))
    xd4, vd4, wd4 = _rhs(R4, v4, w4, m, Jt, Jit, g, uf, ut, fw, fb, tb, ar)
    k4 = _dexpinv(th, w4)
    c = h / 6.0
    xn, vn, wn = np.empty(3), np.empty(3), np.empty(3)
    Rn = np.empty((3, 3))
    xs = add(add(add(xd1, scale(2.0, xd2)), scale(2.0, xd3)), xd4)
    vs = add(add(add(vd1, scale(2.0, vd2)), scale(2.0, vd3)), vd4)
    ws = add(add(add(wd1, scale(2.0, wd2)), scale(2.0, wd3)), wd4)
    ks = add(add(add(k1, scale(2.0, k2)), scale(2.0, k3)), k4)
    Rt = mm(R1, expm(scale(c, ks)))
    for i in range(3):
        xn[i] = x1[i] + c * xs[i]
        vn[i] = v1[i] + c * vs[i]
        wn[i] = w1[i] + c * ws[i]
        for j in range(3):
            Rn[i, j] = Rt[3 * i + j]
    return xn, Rn, vn, wn
