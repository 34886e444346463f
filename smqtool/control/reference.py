"""Desired motion sampled for a controller: x_d, its derivatives, R_d, omega_d (Eqs. (18)-(19))."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from smqtool.control.signals import ReferenceSample
from smqtool.model.platform import Platform
from smqtool.trajectory.inverse_dynamics import attitude_kinematics, bar_alignment, check_task_for_platform
from smqtool.trajectory.tasks.task import Task

FloatArray = NDArray[np.float64]

__all__ = ["Reference", "sample_reference"]


@dataclass(frozen=True)
class Reference:
    """The desired tool pose sampled on the control grid.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Control instants [s].
    x, v, a : ndarray, shape (m, 3)
        Desired tracked-point position x_d^w and its first two derivatives, F_W [m, m/s, m/s^2].
    R : ndarray, shape (m, 3, 3)
        Desired attitude R_d (F_D -> F_W). For rank-5 designs R_d r_e^o is the desired
        pointing direction r_d^w (Eq. (29)).
    w, w_dot : ndarray, shape (m, 3)
        omega_d = (R_d^T R_d_dot)^vee and its derivative, F_D [rad/s, rad/s^2] (Eq. (19)).
    d_e : ndarray, shape (3,)
        Tracked point relative to the system CoM, F_O [m] (zero for ``com`` tasks).
    """

    t: FloatArray
    x: FloatArray
    v: FloatArray
    a: FloatArray
    R: FloatArray
    w: FloatArray
    w_dot: FloatArray
    d_e: FloatArray

    def sample(self, k: int, F_e: FloatArray | None = None) -> ReferenceSample:
        """Row k as a :class:`ReferenceSample`, with the expected external wrench F_e (6,), F_O [N, N m]."""
        return ReferenceSample(self.x[k], self.v[k], self.a[k], self.R[k], self.w[k], self.w_dot[k], F_e)


def sample_reference(platform: Platform, task: Task, t: FloatArray) -> Reference:
    """Sample a task's desired motion at times t (clamped to the task's span).

    Raises
    ------
    TaskError
        When the task asks for what the design cannot do (see
        :func:`smqtool.trajectory.inverse_dynamics.check_task_for_platform`).
    """
    check_task_for_platform(platform, task)
    tt = np.clip(np.asarray(t, dtype=float), task.start, task.start + task.duration)
    k = task.kinematics(tt)
    R, w, wd = attitude_kinematics(k.ypr, k.ypr_rate, k.ypr_acc)
    if task.spec.attitude.pointing:
        A = bar_alignment(platform)
        R = R @ A.T
        w = w @ A.T
        wd = wd @ A.T
    d_e = platform.d_e if task.point == "tool-tip" else np.zeros(3)
    # Beyond the task's end the reference holds its final pose at rest.
    after = np.asarray(t, dtype=float) > task.start + task.duration
    v, a = k.velocity.copy(), k.acceleration.copy()
    v[after] = 0.0
    a[after] = 0.0
    w[after] = 0.0
    wd[after] = 0.0
    return Reference(
        t=np.asarray(t, dtype=float), x=k.position, v=v, a=a, R=R, w=w, w_dot=wd, d_e=np.asarray(d_e, dtype=float)
    )
