"""Path-parameterised dynamics: U = a(s) s_ddot + b(s) s_dot^2 + c(s) along a task's geometric path.

A task fixes a geometric path -- the tracked point p(s) in F_W and the ZYX
attitude angles eta(s) -- for a path parameter s in [0, 1]. Flying it with
any timing s(t) gives, at zero tracking error, the required wrench of Eq. (4)
(see :mod:`smqtool.trajectory.inverse_dynamics`)

    U = M xi_dot + C(omega) xi + G(R) - F_e = a(s) s_ddot + b(s) s_dot^2 + c(s),

the form used by time-optimal path parameterisation (docs/conventions.md §7). With
p' = dp/ds, eta' = d eta/ds and E(eta) the ZYX rate matrix (omega = E eta_dot):

* omega = w_s s_dot with w_s = E eta', and omega_dot = w_s s_ddot + w_ss s_dot^2
  with w_ss = E eta'' + (dE/ds) eta' (the body rate and acceleration of
  :func:`~smqtool.trajectory.inverse_dynamics.attitude_kinematics` evaluated
  with the path derivatives in place of the time derivatives);
* the CoM (Eq. (18), x_c = x_e - R d_e for a tool-tip task) has
  x_c' = p' - R (w_s x d_e) and x_c'' = p'' - R (w_s x (w_s x d_e) + w_ss x d_e);
* translational part: mbar (v_c_dot + omega x v_c) = mbar R^T x_c_ddot, so
  a_f = mbar R^T x_c' and b_f = mbar R^T x_c'';
* rotational part (Coriolis/gyroscopic term -(Jbar omega) x omega):
  a_tau = Jbar w_s and b_tau = Jbar w_ss - (Jbar w_s) x w_s;
* c = G(R) - F_e (the static part; it does not depend on timing).

The path parameter is that of :mod:`smqtool.trajectory.tasks.path`.

Differences to the paper: Section III-B only scales time uniformly; this is
the along-the-path form that the paper leaves to "dynamics-based planning".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.model.platform import Platform
from smqtool.trajectory.inverse_dynamics import (
    _external_body,
    attitude_kinematics,
    bar_alignment,
    check_task_for_platform,
)
from smqtool.trajectory.tasks.path import PathCurve, PathPoints, path_curve
from smqtool.trajectory.tasks.task import Task

FloatArray = NDArray[np.float64]

__all__ = [
    "PathPoints", "GeometricPath", "PathDynamics", "PathKinematics", "geometric_path", "path_dynamics",
    "path_kinematics",
]  # fmt: skip


@dataclass(frozen=True)
class GeometricPath:
    """The geometric path of a task (:class:`~smqtool.trajectory.tasks.path.PathCurve`) with the task it comes from.

    Attributes
    ----------
    task : Task
    curve : PathCurve
    """

    task: Task
    curve: PathCurve

    @property
    def parameter(self) -> str:
        """``arc-length``, ``segments`` or ``time`` (see :class:`~smqtool.trajectory.tasks.path.PathCurve`)."""
        return self.curve.parameter

    @property
    def scale(self) -> float:
        """Arc length [m], weighted segment length [m] or duration [s] (by ``parameter``)."""
        return self.curve.scale

    @property
    def breaks(self) -> FloatArray:
        """Interior stops s (waypoint corners), shape (k,)."""
        return self.curve.breaks

    @property
    def knots(self) -> FloatArray:
        """Interior curvature jumps s, shape (j,)."""
        return self.curve.knots

    def evaluate(self, s: ArrayLike, side: str = "right") -> PathPoints:
        """The path and its s-derivatives at ``s`` (m,) (see :meth:`PathCurve.evaluate`)."""
        return self.curve.evaluate(s, side)


def geometric_path(task: Task) -> GeometricPath:
    """The geometric path of ``task`` (:func:`~smqtool.trajectory.tasks.path.path_curve`).

    Raises
    ------
    TaskError
        ``hover`` tasks (no path), or a path that does not move.
    """
    return GeometricPath(task, path_curve(task.spec, task.trajectory, task.start, task.duration))


@dataclass(frozen=True)
class PathDynamics:
    """Coefficients of U = a s_ddot + b s_dot^2 + c at path parameters s.

    Attributes
    ----------
    s : ndarray, shape (m,)
        Path parameter in [0, 1].
    a, b, c : ndarray, shape (m, 6)
        [u_f; u_tau] coefficients, F_O at the system CoM [N, N m] (s is
        dimensionless, so s_dot is in 1/s and a s_ddot is in N, N m).
    R : ndarray, shape (m, 3, 3)
        R_d(s), F_O -> F_W.
    points : PathPoints
        The tracked point's path (for limits on its velocity/acceleration).
    """

    s: FloatArray
    a: FloatArray
    b: FloatArray
    c: FloatArray
    R: FloatArray
    points: PathPoints

    def at(self, i: int) -> PathDynamics:
        """The coefficients at grid point ``i`` alone (arrays of length 1; a leading vertex axis stays)."""
        sl = slice(i, i + 1)
        P = self.points
        pts = PathPoints(P.s[sl], P.position[sl], P.d1[sl], P.d2[sl], P.ypr[sl], P.ypr_d1[sl], P.ypr_d2[sl])
        a, b, c = self.a[..., sl, :], self.b[..., sl, :], self.c[..., sl, :]
        return PathDynamics(self.s[sl], a, b, c, self.R[sl], pts)

    def wrench(self, sdot: ArrayLike, sddot: ArrayLike) -> FloatArray:
        """U = a s_ddot + b s_dot^2 + c, shape (m, 6), for s_dot, s_ddot of shape (m,) [1/s, 1/s^2]."""
        sd = np.asarray(sdot, dtype=float)[:, None]
        sdd = np.asarray(sddot, dtype=float)[:, None]
        return np.asarray(self.a * sdd + self.b * sd**2 + self.c)


@dataclass(frozen=True)
class PathKinematics:
    """The path's kinematics in s at grid points: what a(s), b(s), c(s) are made of.

    Attributes
    ----------
    R : ndarray, shape (m, 3, 3)
        R_d(s), F_O -> F_W.
    w1, w2 : ndarray, shape (m, 3)
        w_s and w_ss (omega = w_s s_dot, omega_dot = w_s s_ddot + w_ss s_dot^2), F_O [rad].
    x1, x2 : ndarray, shape (m, 3)
        x_c' and x_c'' of the design's CoM, F_W [m].
    ext : ndarray, shape (m, 6)
        The task's external wrench F_e in F_O at the CoM [N, N m].
    points : PathPoints
    """

    R: FloatArray
    w1: FloatArray
    w2: FloatArray
    x1: FloatArray
    x2: FloatArray
    ext: FloatArray
    points: PathPoints


def path_kinematics(platform: Platform, path: GeometricPath, s: ArrayLike, side: str = "right") -> PathKinematics:
    """The kinematics of ``path`` flown by ``platform``'s CoM (module docstring; see :func:`path_dynamics`)."""
    task = path.task
    check_task_for_platform(platform, task)
    P = path.evaluate(s, side)
    R, w1, w2 = attitude_kinematics(P.ypr, P.ypr_d1, P.ypr_d2)
    if task.spec.attitude.pointing:
        A = bar_alignment(platform)
        R, w1, w2 = R @ A.T, w1 @ A.T, w2 @ A.T
    x1, x2 = P.d1, P.d2
    if task.point == "tool-tip":
        de = platform.d_e
        c1 = np.cross(w1, de)
        x1 = x1 - np.einsum("mij,mj->mi", R, c1)
        x2 = x2 - np.einsum("mij,mj->mi", R, np.cross(w1, c1) + np.cross(w2, de))
    return PathKinematics(R, w1, w2, x1, x2, _external_body(platform, task, R), P)


def path_dynamics(platform: Platform, path: GeometricPath, s: ArrayLike, side: str = "right") -> PathDynamics:
    """a(s), b(s), c(s) of ``path`` flown by ``platform`` (module docstring).

    Parameters
    ----------
    platform : Platform
    path : GeometricPath
    s : array_like, shape (m,)
        Path parameters in [0, 1].
    side : {"right", "left"}
        Which segment a waypoint belongs to (see :meth:`GeometricPath.evaluate`).

    Raises
    ------
    TaskError
        The task cannot be asked of the design (see
        :func:`~smqtool.trajectory.inverse_dynamics.check_task_for_platform`).
    """
    k = path_kinematics(platform, path, s, side)
    R, w1, w2 = k.R, k.w1, k.w2
    J = platform.Jbar
    mb = platform.mbar
    a = np.column_stack([mb * np.einsum("mji,mj->mi", R, k.x1), w1 @ J.T])
    b = np.column_stack([mb * np.einsum("mji,mj->mi", R, k.x2), w2 @ J.T - np.cross(w1 @ J.T, w1)])
    G = np.zeros_like(a)
    G[:, :3] = -mb * platform.gravity * R[:, 2, :]  # -mbar g R^T e3
    c = G - k.ext
    return PathDynamics(k.points.s, a, b, c, R, k.points)
