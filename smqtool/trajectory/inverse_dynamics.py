"""Required control wrench U_d(t) by inverse dynamics at zero tracking error (Eqs. (4), (18), (19)).

With the platform exactly on the desired trajectory (R_o = R_d, x_e = x_d,
xi = xi_d), the control (20) reduces to its feed-forward part and Eq. (4) gives

    U_d = M xi_d_dot + C(omega_d) xi_d + G(R_d) - F_e,

with xi_d = [v_c; omega_d] (F_O), v_c = R_d^T x_c_dot. A tool-tip task is
mapped to the CoM by Eq. (18): x_c = x_e - R_d d_e, so
x_c_dot = x_e_dot - R_d S(omega) d_e and
x_c_ddot = x_e_ddot - R_d (S(omega)^2 + S(omega_dot)) d_e.
The attitude comes from ZYX angles: with R = Rz(yaw) Ry(pitch) Rx(roll) the
body rate is omega = [r' - y' sp, p' cr + y' cp sr, -p' sr + y' cp cr]
(s/c = sin/cos of pitch p and roll r), differentiated analytically.

The wrench splits into the timing-free part U_static = G(R_d) - F_e and the
dynamic part U_dyn = M xi_d_dot + C xi_d, which scales as 1/alpha^2 under
uniform time scaling x_d(t / alpha) (docs/conventions.md §7).

Rank-5 (S2Q-like) designs: roll about the bar is not controllable (Eq. (16));
the task's attitude is the bar's pointing direction r_d^w = R_d r_e^o (Eqs.
(27)-(29)). R_d is not unique (Section V); we take
R_d = R_ypr(yaw, pitch, 0) A^T with A the smallest rotation taking e1 to
r_e^o, so for a bar along N^o (the S2Q prototype) R_d = R_ypr(yaw, pitch, 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.errors import TaskError
from smqtool.geometry.so3 import exp_so3, hat
from smqtool.model.platform import Platform
from smqtool.trajectory.tasks.task import Task

FloatArray = NDArray[np.float64]

__all__ = [
    "RequiredWrench",
    "attitude_kinematics",
    "bar_alignment",
    "check_task_for_platform",
    "external_wrench_body",
    "required_wrench",
]

E1 = np.array([1.0, 0.0, 0.0])
E3 = np.array([0.0, 0.0, 1.0])
#: Roll below this counts as zero for rank-5 designs [rad].
ROLL_TOL = 1e-9


@dataclass(frozen=True)
class RequiredWrench:
    """U_d(t) along a task at zero tracking error.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Sample times [s].
    U, U_static, U_dyn : ndarray, shape (m, 6)
        [u_f; u_tau], F_O at the system CoM x_c [N, N m]; U = U_static + U_dyn.
    R : ndarray, shape (m, 3, 3)
        R_d (F_O -> F_W).
    x_c : ndarray, shape (m, 3)
        System CoM position, F_W [m].
    xi, xi_dot : ndarray, shape (m, 6)
        xi_d = [v_c; omega_d] and its time derivative, F_O [m/s, rad/s; m/s^2, rad/s^2].
    """

    t: FloatArray
    U: FloatArray
    U_static: FloatArray
    U_dyn: FloatArray
    R: FloatArray
    x_c: FloatArray
    xi: FloatArray
    xi_dot: FloatArray


def _rot_batch(ypr: FloatArray) -> FloatArray:
    y, p, r = ypr[:, 0], ypr[:, 1], ypr[:, 2]
    cy, sy, cp, sp, cr, sr = np.cos(y), np.sin(y), np.cos(p), np.sin(p), np.cos(r), np.sin(r)
    R = np.empty((ypr.shape[0], 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = cy * cp, -sy * cr + cy * sp * sr, sy * sr + cy * sp * cr
    R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = sy * cp, cy * cr + sy * sp * sr, -cy * sr + sy * sp * cr
    R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = -sp, cp * sr, cp * cr
    return R


def attitude_kinematics(ypr: ArrayLike, rate: ArrayLike, acc: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """R, body angular velocity and acceleration from ZYX angles and their derivatives.

    Parameters
    ----------
    ypr, rate, acc : array_like, shape (m, 3)
        [yaw, pitch, roll] [rad], first and second time derivatives [rad/s, rad/s^2].

    Returns
    -------
    R : ndarray, shape (m, 3, 3)
        Rz(yaw) Ry(pitch) Rx(roll), F_O -> F_W.
    omega : ndarray, shape (m, 3)
        (R^T R_dot)^vee, F_O [rad/s] (Eq. (19)).
    omega_dot : ndarray, shape (m, 3)
        Its time derivative, F_O [rad/s^2].
    """
    a = np.atleast_2d(np.asarray(ypr, dtype=float))
    d = np.atleast_2d(np.asarray(rate, dtype=float))
    dd = np.atleast_2d(np.asarray(acc, dtype=float))
    p, r = a[:, 1], a[:, 2]
    yd, pd, rd = d[:, 0], d[:, 1], d[:, 2]
    ydd, pdd, rdd = dd[:, 0], dd[:, 1], dd[:, 2]
    cp, sp, cr, sr = np.cos(p), np.sin(p), np.cos(r), np.sin(r)
    w = np.column_stack([rd - yd * sp, pd * cr + yd * cp * sr, -pd * sr + yd * cp * cr])
    wd = np.column_stack(
        [
            rdd - ydd * sp - yd * pd * cp,
            pdd * cr - pd * rd * sr + ydd * cp * sr - yd * pd * sp * sr + yd * rd * cp * cr,
            -pdd * sr - pd * rd * cr + ydd * cp * cr - yd * pd * sp * cr - yd * rd * cp * sr,
        ]
    )
    return _rot_batch(a), w, wd


def bar_alignment(platform: Platform) -> FloatArray:
    """A (3, 3): the smallest rotation with A e1 = r_e^o = (d_n - d_1)/|d_n - d_1| (Eq. (27))."""
    r = platform.d[-1] - platform.d[0]
    r = r / np.linalg.norm(r)
    axis = np.cross(E1, r)
    s, c = float(np.linalg.norm(axis)), float(E1 @ r)
    if s < 1e-12:
        return np.eye(3) if c > 0 else exp_so3(math.pi * E3)
    return exp_so3(axis / s * math.atan2(s, c))


def check_task_for_platform(platform: Platform, task: Task) -> None:
    """Reject task/design combinations that cannot be asked for.

    Raises
    ------
    TaskError
        Tool-tip task (or force at the tool tip) on a design without a tool tip;
        rank < 5; roll asked of a rank-5 design (rotation about the bar is
        unactuated, Eq. (16)); a pointing attitude on a rank-6 design.
    """
    spec = task.spec
    src = spec.source
    if spec.point == "tool-tip" and platform.tool_tip is None:
        raise TaskError(src, "point", f"tool-tip, but design {platform.name} has no tool_tip")
    ew = spec.external_wrench
    if ew is not None and ew.point == "tool-tip" and platform.tool_tip is None:
        raise TaskError(src, "external_wrench.point", f"tool-tip, but design {platform.name} has no tool_tip")
    rank = platform.actuation.rank
    if rank < 5:
        raise TaskError(
            src, "", f"design {platform.name} has rank {rank} < 5: it cannot track a trajectory in R^3 x S^2"
        )
    if rank == 6 and spec.attitude.pointing:
        raise TaskError(
            src,
            "attitude.pointing",
            f"design {platform.name} is fully actuated: give yaw_deg/pitch_deg/roll_deg instead",
        )
    if rank == 5:
        if task.max_abs_roll > ROLL_TOL:
            raise TaskError(
                src,
                task.roll_field,
                f"design {platform.name} is rank 5: roll about its bar is not controllable (Eq. (16)); "
                "give attitude.pointing {yaw_deg, pitch_deg} or roll 0",
            )
        A = bar_alignment(platform)
        if not spec.attitude.pointing and not np.allclose(A, np.eye(3), atol=1e-9):
            raise TaskError(
                src,
                "attitude",
                f"design {platform.name} is rank 5 with its bar off N^o: give attitude.pointing {{yaw_deg, pitch_deg}}",
            )


def external_wrench_body(platform: Platform, task: Task, R: FloatArray) -> FloatArray:
    """The task's expected external wrench F_e in F_O at x_c, shape (m, 6) [N, N m].

    Parameters
    ----------
    R : ndarray, shape (m, 3, 3)
        Attitudes at which to express a world-frame wrench.
    """
    m = R.shape[0]
    ew = task.spec.external_wrench
    if ew is None:
        return np.zeros((m, 6))
    if ew.frame == "world":
        f = np.einsum("mji,j->mi", R, ew.force)
        tau = np.einsum("mji,j->mi", R, ew.torque)
    else:
        f = np.tile(ew.force, (m, 1))
        tau = np.tile(ew.torque, (m, 1))
    if ew.point == "tool-tip":
        tau = tau + np.cross(platform.d_e, f)
    return np.column_stack([f, tau])


def required_wrench(platform: Platform, task: Task, t: ArrayLike) -> RequiredWrench:
    """U_d at times ``t`` (m,) [s] (Eq. (4) with (18)-(19) at zero tracking error).

    Parameters
    ----------
    platform : Platform
    task : Task
    t : array_like, shape (m,)
        Sample times [s].

    Returns
    -------
    RequiredWrench

    Raises
    ------
    TaskError
        See :func:`check_task_for_platform`.
    """
    check_task_for_platform(platform, task)
    k = task.kinematics(t)
    R, w, wd = attitude_kinematics(k.ypr, k.ypr_rate, k.ypr_acc)
    if task.spec.attitude.pointing:
        A = bar_alignment(platform)
        R = R @ A.T
        w = w @ A.T  # (R A^T)^T d/dt(R A^T) = S(A omega): rows become A omega
        wd = wd @ A.T
    if task.point == "tool-tip":
        de = platform.d_e
        Sw = hat(w)
        x_c = k.position - R @ de
        v_w = k.velocity - np.einsum("mij,mj->mi", R, np.cross(w, de))
        a_w = k.acceleration - np.einsum("mij,mj->mi", R, np.einsum("mij,mjk,k->mi", Sw, Sw, de) + np.cross(wd, de))
    else:
        x_c, v_w, a_w = k.position, k.velocity, k.acceleration
    v_c = np.einsum("mji,mj->mi", R, v_w)  # R^T x_c_dot, F_O
    v_c_dot = np.einsum("mji,mj->mi", R, a_w) - np.cross(w, v_c)
    xi = np.column_stack([v_c, w])
    xi_dot = np.column_stack([v_c_dot, wd])
    J = platform.Jbar
    # Eq. (4): M xi_dot + C(omega) xi, C = blkdiag(S(mbar omega), -S(Jbar omega))
    U_dyn = np.column_stack(
        [
            platform.mbar * (v_c_dot + np.cross(w, v_c)),
            wd @ J.T - np.cross(w @ J.T, w),
        ]
    )
    G = np.zeros_like(U_dyn)
    G[:, :3] = -platform.mbar * platform.gravity * R[:, 2, :]  # -mbar g R^T e3 (row 3 of R)
    U_static = G - external_wrench_body(platform, task, R)
    return RequiredWrench(k.t, U_static + U_dyn, U_static, U_dyn, R, x_c, xi, xi_dot)


#: Former private name, kept for callers inside the package.
_external_body = external_wrench_body
