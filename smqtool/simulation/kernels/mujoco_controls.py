"""Compiled (numba) per-step controls of the MuJoCo plant: the quadrotors' attitude loops and the external wrench.

Called between ``mj_step1`` and ``mj_step2``: it reads the body attitudes
(``xmat``) and velocities (``cvel``) that ``mj_step1`` computed and writes the
actuator controls (``ctrl``) and the frame's applied wrench (``xfrc_applied``)
in place, so one MuJoCo step costs one call from Python.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["GAIN_BANDWIDTH", "GAIN_DAMPING", "attitude_controls"]

#: Entries of the attitude loops' ``gains`` (2,): natural frequency [rad/s], damping ratio.
GAIN_BANDWIDTH, GAIN_DAMPING = 0, 1


@nb.njit(cache=True)
def _commanded_attitude(Ri: FloatArray, b0: float, b1: float, b2: float, Rc: FloatArray) -> None:
    """Eq. (46): write into Rc the attitude with Ri's yaw whose thrust axis Rc e3 is the unit vector b (F_W)."""
    yaw = np.arctan2(Ri[3], Ri[0])  # Ri row-major (9,): R[1,0], R[0,0]
    cy, sy = np.cos(yaw), np.sin(yaw)
    l0 = cy * b0 + sy * b1  # Rz(yaw)^T b
    l1 = -sy * b0 + cy * b1
    roll = -np.arcsin(min(1.0, max(-1.0, l1)))
    pitch = np.arctan2(l0, b2)
    cp, sp, cr, sr = np.cos(pitch), np.sin(pitch), np.cos(roll), np.sin(roll)
    Rc[0, 0], Rc[0, 1], Rc[0, 2] = cy * cp, -sy * cr + cy * sp * sr, sy * sr + cy * sp * cr
    Rc[1, 0], Rc[1, 1], Rc[1, 2] = sy * cp, cy * cr + sy * sp * sr, -cy * sr + sy * sp * cr
    Rc[2, 0], Rc[2, 1], Rc[2, 2] = -sp, cp * sr, cp * cr


@nb.njit(cache=True)
def attitude_controls(
    xmat: FloatArray,
    cvel: FloatArray,
    ctrl: FloatArray,
    xfrc: FloatArray,
    ids: IntArray,
    frame_id: int,
    Lcmd: FloatArray,
    lam_bar: FloatArray,
    J: FloatArray,
    gains: FloatArray,
    wrench: FloatArray,
    x_c: FloatArray,
) -> None:
    """Write every quadrotor's thrust and attitude-loop torques, and the frame's applied wrench.

    Parameters
    ----------
    xmat : ndarray, shape (nbody, 9)
        MuJoCo body attitudes (row-major body-to-world rotations).
    cvel : ndarray, shape (nbody, 6)
        MuJoCo body velocities; ``cvel[b, :3]`` is the angular velocity, F_W [rad/s].
    ctrl : ndarray, shape (nu,)
        Actuator controls, written: thrust lambda_i [N] and body torques [N m].
    xfrc : ndarray, shape (nbody, 6)
        Applied force/torque at each body's CoM, F_W; row ``frame_id`` is written.
    ids : ndarray of int, shape (n, 5)
        Per quadrotor: body id, thrust actuator, tau_x, tau_y, tau_z actuators.
    frame_id : int
        Body id of the frame.
    Lcmd : ndarray, shape (n, 3)
        Commanded thrust vectors Lambda_i, F_O [N].
    lam_bar : ndarray, shape (n,)
        Thrust bounds [N].
    J : ndarray, shape (n, 3, 3)
        Quadrotor inertias about their CoMs, body frame [kg m^2].
    gains : ndarray, shape (2,)
        Attitude-loop natural frequency [rad/s] and damping ratio.
    wrench : ndarray, shape (6,)
        External force [N] and torque [N m] on the frame, F_W, acting at the system CoM.
    x_c : ndarray, shape (3,)
        System CoM x_c^o, F_O [m] (the frame body's CoM is its origin).

    Notes
    -----
    Per quadrotor i: ``b = R_o Lambda_i / |Lambda_i|``, the command R_c of
    Eq. (46) keeping the current yaw, ``e_R = vee(R_c^T R_i - R_i^T R_c) / 2``
    and ``tau = -wn^2 J e_R - 2 zeta wn J w + w x J w`` (body frame), as the
    ``quadrotors`` plant's loop. Below 1e-9 N of command the attitude is held.
    Written out in scalars (no temporaries, no BLAS calls on 3x3 products), which
    makes it longer than 80 lines but about 5x faster than the matrix form; the
    test suite checks it against a numpy transcription.
    """
    n = ids.shape[0]
    fb = frame_id
    Ro = xmat[fb]  # row-major (9,)
    wn, z = gains[GAIN_BANDWIDTH], gains[GAIN_DAMPING]
    Rc = np.empty((3, 3))
    E = np.empty((3, 3))
    wi = np.empty(3)
    eR = np.empty(3)
    b = np.empty(3)
    for i in range(n):
        bi = ids[i, 0]
        Ri = xmat[bi]
        for r in range(3):  # body rate: w = Ri^T w_world
            wi[r] = Ri[r] * cvel[bi, 0] + Ri[3 + r] * cvel[bi, 1] + Ri[6 + r] * cvel[bi, 2]
        lc = np.sqrt(Lcmd[i, 0] ** 2 + Lcmd[i, 1] ** 2 + Lcmd[i, 2] ** 2)
        eR[:] = 0.0
        if lc > 1e-9:
            for r in range(3):  # b = R_o Lambda_i / |Lambda_i|, F_W
                b[r] = (Ro[3 * r] * Lcmd[i, 0] + Ro[3 * r + 1] * Lcmd[i, 1] + Ro[3 * r + 2] * Lcmd[i, 2]) / lc
            _commanded_attitude(Ri, b[0], b[1], b[2], Rc)
            for r in range(3):  # E = Rc^T Ri - Ri^T Rc
                for c in range(3):
                    acc = 0.0
                    for k in range(3):
                        acc += Rc[k, r] * Ri[3 * k + c] - Ri[3 * k + r] * Rc[k, c]
                    E[r, c] = acc
            eR[0], eR[1], eR[2] = 0.5 * E[2, 1], 0.5 * E[0, 2], 0.5 * E[1, 0]
        Ji = J[i]
        Jw0 = Ji[0, 0] * wi[0] + Ji[0, 1] * wi[1] + Ji[0, 2] * wi[2]
        Jw1 = Ji[1, 0] * wi[0] + Ji[1, 1] * wi[1] + Ji[1, 2] * wi[2]
        Jw2 = Ji[2, 0] * wi[0] + Ji[2, 1] * wi[1] + Ji[2, 2] * wi[2]
        kp, kd = wn * wn, 2.0 * z * wn
        t0 = -kp * (Ji[0, 0] * eR[0] + Ji[0, 1] * eR[1] + Ji[0, 2] * eR[2]) - kd * Jw0 + wi[1] * Jw2 - wi[2] * Jw1
        t1 = -kp * (Ji[1, 0] * eR[0] + Ji[1, 1] * eR[1] + Ji[1, 2] * eR[2]) - kd * Jw1 + wi[2] * Jw0 - wi[0] * Jw2
        t2 = -kp * (Ji[2, 0] * eR[0] + Ji[2, 1] * eR[1] + Ji[2, 2] * eR[2]) - kd * Jw2 + wi[0] * Jw1 - wi[1] * Jw0
        if lam_bar[i] <= 0.0:  # a dead quadrotor: no thrust, no attitude torques
            t0 = t1 = t2 = 0.0
        ctrl[ids[i, 1]] = min(lc, lam_bar[i])
        ctrl[ids[i, 2]] = t0
        ctrl[ids[i, 3]] = t1
        ctrl[ids[i, 4]] = t2
    # external wrench at the system CoM, moved to the frame's CoM (its origin): arm = R_o x_c, F_W
    a0 = Ro[0] * x_c[0] + Ro[1] * x_c[1] + Ro[2] * x_c[2]
    a1 = Ro[3] * x_c[0] + Ro[4] * x_c[1] + Ro[5] * x_c[2]
    a2 = Ro[6] * x_c[0] + Ro[7] * x_c[1] + Ro[8] * x_c[2]
    for k in range(3):
        xfrc[fb, k] = wrench[k]
    xfrc[fb, 3] = wrench[3] + a1 * wrench[2] - a2 * wrench[1]
    xfrc[fb, 4] = wrench[4] + a2 * wrench[0] - a0 * wrench[2]
    xfrc[fb, 5] = wrench[5] + a0 * wrench[1] - a1 * wrench[0]
