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

from smqtool.geometry._nb import cross_nb, expm_so3_nb

FloatArray = NDArray[np.float64]

__all__ = ["rigid_step"]


@nb.njit(cache=True)
def _rhs(
    R: FloatArray,
    v: FloatArray,
    w: FloatArray,
    m: float,
    J: FloatArray,
    Jinv: FloatArray,
    g: float,
    U: FloatArray,
    f_world: FloatArray,
    f_body: FloatArray,
    tau_body: FloatArray,
    arm: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(x_dot, v_dot, w_dot) of Eq. (4): M xi_dot + C xi + G = U + F_e."""
    fe = R.T @ f_world + f_body
    te = tau_body + cross_nb(arm, fe)
    xd = R @ v
    # v_dot = (u_f + f_e)/m - w x v + g R^T e3
    vd = (U[:3] + fe) / m - cross_nb(w, v) + g * R[2, :]
    Jw = J @ w
    wd = Jinv @ (U[3:] + te + cross_nb(Jw, w))
    return xd, vd, wd


@nb.njit(cache=True)
def _dexpinv(th: FloatArray, w: FloatArray) -> FloatArray:
    c1 = cross_nb(th, w)
    return w + 0.5 * c1 + cross_nb(th, c1) / 12.0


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
    """One RKMK4 step of length h [s]; returns the new (x, R, v, w)."""
    z = np.zeros(3)
    xd1, vd1, wd1 = _rhs(R, v, w, m, J, Jinv, g, U, f_world, f_body, tau_body, arm)
    k1 = _dexpinv(z, w)
    th = 0.5 * h * k1
    w2 = w + 0.5 * h * wd1
    v2 = v + 0.5 * h * vd1
    R2 = R @ expm_so3_nb(th)
    xd2, vd2, wd2 = _rhs(R2, v2, w2, m, J, Jinv, g, U, f_world, f_body, tau_body, arm)
    k2 = _dexpinv(th, w2)
    th = 0.5 * h * k2
    w3 = w + 0.5 * h * wd2
    v3 = v + 0.5 * h * vd2
    R3 = R @ expm_so3_nb(th)
    xd3, vd3, wd3 = _rhs(R3, v3, w3, m, J, Jinv, g, U, f_world, f_body, tau_body, arm)
    k3 = _dexpinv(th, w3)
    th = h * k3
    w4 = w + h * wd3
    v4 = v + h * vd3
    R4 = R @ expm_so3_nb(th)
    xd4, vd4, wd4 = _rhs(R4, v4, w4, m, J, Jinv, g, U, f_world, f_body, tau_body, arm)
    k4 = _dexpinv(th, w4)
    xn = x + h / 6.0 * (xd1 + 2 * xd2 + 2 * xd3 + xd4)
    vn = v + h / 6.0 * (vd1 + 2 * vd2 + 2 * vd3 + vd4)
    wn = w + h / 6.0 * (wd1 + 2 * wd2 + 2 * wd3 + wd4)
    Rn = R @ expm_so3_nb(h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4))
    return xn, Rn, vn, wn
