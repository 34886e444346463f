"""Path-parameterised dynamics: U = a(s) s_ddot + b(s) s_dot^2 + c(s) along a task's geometric path.

A task fixes a geometric path -- the tracked point p(s) in F_W and the ZYX
attitude angles eta(s) -- for a path parameter s in [0, 1]. Flying it with
any timing s(t) gives, at zero tracking error, the required wrench of Eq. (4)
(see :mod:`smqtool.trajectory.inverse_dynamics`)

    U = M xi_dot + C(omega) xi + G(R) - F_e = a(s) s_ddot + b(s) s_dot^2 + c(s),

the form used by time-optimal path parameterisation (NOTES.md §7). With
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

Path parameter (documented choice):

* ``line``, ``circle``, ``rectangle``: s is the fraction of arc length (the
  primitive with a constant-speed timing law over a unit duration), whatever
  timing the task file gives;
* ``waypoints``: the path is the chain of straight segments between
  consecutive waypoints in (position, angles) space (the minimum-jerk
  segments of the task trace exactly these); s is affine along each segment,
  the segment getting a share of [0, 1] proportional to
  |Delta p| + (1 m/rad) |Delta eta|. Zero-length segments (holds) are dropped,
  and every interior waypoint is a *stop* (``breaks``): the direction of
  motion changes there, so the path speed must vanish (the task as given
  stops there too);
* ``sampled`` tasks: s = (t - t_0) / T, the CSV's own time normalised to
  [0, 1] (the curve the spline traces; where the CSV stands still, p' = 0 and
  the path does not move there);
* ``hover`` has no path (it cannot be retimed).

Differences to the paper: Section III-B only scales time uniformly; this is
the along-the-path form that the paper leaves to "dynamics-based planning".
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.design.task_loader import (
    CircleSpec,
    HoverSpec,
    LineSpec,
    RectangleSpec,
    TimingSpec,
    WaypointsSpec,
)
from smqtool.errors import TaskError
from smqtool.model.platform import Platform
from smqtool.trajectory.inverse_dynamics import (
    _external_body,
    attitude_kinematics,
    bar_alignment,
    check_task_for_platform,
)
from smqtool.trajectory.primitives import Primitive, build_primitive
from smqtool.trajectory.sampled import SampledTrajectory

if TYPE_CHECKING:
    from smqtool.trajectory.profile import ProfileTrajectory
from smqtool.trajectory.task import Task

FloatArray = NDArray[np.float64]

__all__ = ["PathPoints", "GeometricPath", "PathDynamics", "geometric_path", "path_dynamics"]

#: Offset [in s] for evaluating a primitive path just left of a point (the piece ending at a knot).
_LEFT = 1e-9


@dataclass(frozen=True)
class PathPoints:
    """A geometric path sampled at parameters s.

    Attributes
    ----------
    s : ndarray, shape (m,)
        Path parameter in [0, 1].
    position, d1, d2 : ndarray, shape (m, 3)
        Tracked point p(s), dp/ds, d2p/ds2, F_W (NED) [m, m, m].
    ypr, ypr_d1, ypr_d2 : ndarray, shape (m, 3)
        ZYX angles eta(s) [rad] and their first two s-derivatives [rad].
    """

    s: FloatArray
    position: FloatArray
    d1: FloatArray
    d2: FloatArray
    ypr: FloatArray
    ypr_d1: FloatArray
    ypr_d2: FloatArray


@dataclass(frozen=True)
class GeometricPath:
    """The geometric path of a task, evaluable at s in [0, 1].

    Attributes
    ----------
    task : Task
        The task it comes from.
    parameter : str
        ``arc-length`` (s = fraction of arc length), ``segments`` (waypoints:
        affine along each segment) or ``time`` (s = (t - t_0)/T).
    scale : float
        Arc length L [m] for ``arc-length``, the weighted length of
        ``segments`` [m], the task duration T [s] for ``time``.
    breaks : ndarray, shape (k,)
        Interior points s where the path must stop (waypoint corners); empty otherwise.
    knots : ndarray, shape (j,)
        Interior points s where the path's curvature jumps (e.g. where the
        rectangle's arcs meet its sides); the retiming puts grid points there
        so that no grid interval straddles a jump of a(s), b(s).
    """

    task: Task
    parameter: str
    scale: float
    breaks: FloatArray
    knots: FloatArray
    _trajectory: Primitive | SampledTrajectory | ProfileTrajectory | None
    _t0: float
    _T: float
    _knots: FloatArray | None = None  # (K+1,) s at the waypoints
    _P: FloatArray | None = None  # (K+1, 3) positions [m]
    _A: FloatArray | None = None  # (K+1, 3) angles [rad]

    def evaluate(self, s: ArrayLike, side: str = "right") -> PathPoints:
        """The path and its s-derivatives at ``s`` (m,) (clipped to [0, 1]).

        At a waypoint the derivatives are those of the segment that starts there
        (``side="right"``) or ends there (``side="left"``); at s = 0 and s = 1
        those of the first and last segment.
        """
        ss = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, 1.0)
        if self._knots is not None and self._P is not None and self._A is not None:
            kn = self._knots
            k = np.clip(np.searchsorted(kn, ss, side="right" if side == "right" else "left") - 1, 0, kn.size - 2)
            h = (kn[k + 1] - kn[k])[:, None]
            sig = (ss - kn[k])[:, None] / h
            dP = self._P[k + 1] - self._P[k]
            dA = self._A[k + 1] - self._A[k]
            z = np.zeros((ss.size, 3))
            return PathPoints(ss, self._P[k] + dP * sig, dP / h, z, self._A[k] + dA * sig, dA / h, z.copy())
        assert self._trajectory is not None
        if side == "left":  # just before s: the smooth piece that ends at a knot
            ss = np.where(ss > _LEFT, ss - _LEFT, ss)
        k = self._trajectory.evaluate(self._t0 + ss * self._T)
        T = self._T
        return PathPoints(
            ss, k.position, k.velocity * T, k.acceleration * T**2, k.ypr, k.ypr_rate * T, k.ypr_acc * T**2
        )


def geometric_path(task: Task) -> GeometricPath:
    """The geometric path of ``task`` (see the module docstring for the parameter).

    Raises
    ------
    TaskError
        ``hover`` tasks (no path), or a path that does not move.
    """
    tr = task.spec.trajectory
    src = task.spec.source
    if isinstance(tr, HoverSpec):
        raise TaskError(src, "trajectory.primitive", "hover has no path to retime (nothing moves)")
    if isinstance(tr, LineSpec | CircleSpec | RectangleSpec):
        unit = replace(tr, duration=1.0, timing=TimingSpec("constant"))
        prim = build_primitive(unit, task.spec.attitude.ypr)
        k = prim.evaluate(np.array([0.5]))
        L = float(np.linalg.norm(k.velocity[0]))
        path = GeometricPath(task, "arc-length", L, np.zeros(0), np.zeros(0), prim, 0.0, 1.0)
        path = replace(path, knots=_curvature_jumps(path))
    elif isinstance(tr, WaypointsSpec):
        path = _segments_path(task, tr)
    else:
        path = GeometricPath(
            task, "time", task.duration, np.zeros(0), np.zeros(0), task.trajectory, task.start, task.duration
        )
    probe = path.evaluate(np.linspace(0.0, 1.0, 101))
    moves = np.ptp(probe.position, axis=0).max() + np.ptp(probe.ypr, axis=0).max()
    if not moves > 1e-9:
        raise TaskError(src, "trajectory", "the path does not move (nothing to retime)")
    return path


def _curvature_jumps(path: GeometricPath, m: int = 20001) -> FloatArray:
    """Interior s where d2p/ds2 jumps by more than a quarter of its largest size, located by bisection.

    Returns the point just right of each jump (within 1e-13 in s).
    """
    s = np.linspace(0.0, 1.0, m)
    d2 = path.evaluate(s).d2
    big = float(np.abs(d2).max())
    if big == 0:
        return np.zeros(0)
    jump = np.linalg.norm(np.diff(d2, axis=0), axis=1)
    out = []
    for k in np.flatnonzero(jump > 0.25 * big):
        lo, hi = float(s[k]), float(s[k + 1])
        ref = path.evaluate(np.array([lo])).d2[0]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if np.linalg.norm(path.evaluate(np.array([mid])).d2[0] - ref) > 0.5 * jump[k]:
                hi = mid
            else:
                lo = mid
            if hi - lo < 1e-13:
                break
        out.append(hi)
    return np.asarray(out, dtype=float)


def _segments_path(task: Task, tr: WaypointsSpec) -> GeometricPath:
    P = np.array([w.position for w in tr.points])
    A = np.array([w.ypr for w in tr.points])
    lengths = np.linalg.norm(np.diff(P, axis=0), axis=1) + np.linalg.norm(np.diff(A, axis=0), axis=1)
    keep = np.concatenate([[True], lengths > 1e-12])
    P, A = P[keep], A[keep]
    lengths = lengths[lengths > 1e-12]
    if lengths.size == 0:
        raise TaskError(task.spec.source, "trajectory.points", "the waypoints do not move (nothing to retime)")
    total = float(lengths.sum())
    knots = np.concatenate([[0.0], np.cumsum(lengths) / total])
    knots[-1] = 1.0
    return GeometricPath(task, "segments", total, knots[1:-1].copy(), np.zeros(0), None, 0.0, 1.0, knots, P, A)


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
        """The coefficients at grid point ``i`` alone (arrays of length 1)."""
        sl = slice(i, i + 1)
        P = self.points
        pts = PathPoints(P.s[sl], P.position[sl], P.d1[sl], P.d2[sl], P.ypr[sl], P.ypr_d1[sl], P.ypr_d2[sl])
        return PathDynamics(self.s[sl], self.a[sl], self.b[sl], self.c[sl], self.R[sl], pts)

    def wrench(self, sdot: ArrayLike, sddot: ArrayLike) -> FloatArray:
        """U = a s_ddot + b s_dot^2 + c, shape (m, 6), for s_dot, s_ddot of shape (m,) [1/s, 1/s^2]."""
        sd = np.asarray(sdot, dtype=float)[:, None]
        sdd = np.asarray(sddot, dtype=float)[:, None]
        return np.asarray(self.a * sdd + self.b * sd**2 + self.c)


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
    J = platform.Jbar
    mb = platform.mbar
    a = np.column_stack([mb * np.einsum("mji,mj->mi", R, x1), w1 @ J.T])
    b = np.column_stack([mb * np.einsum("mji,mj->mi", R, x2), w2 @ J.T - np.cross(w1 @ J.T, w1)])
    G = np.zeros_like(a)
    G[:, :3] = -mb * platform.gravity * R[:, 2, :]  # -mbar g R^T e3
    c = G - _external_body(platform, task, R)
    return PathDynamics(P.s, a, b, c, R, P)
