"""The geometric path of a task: p(s) and the ZYX angles eta(s) for a path parameter s in [0, 1].

A task's motion, with its timing removed, is a curve in (position, attitude)
space. :func:`path_curve` builds it from a task spec and its evaluable
trajectory (no :class:`~smqtool.trajectory.tasks.task.Task` needed, so a profile
task can be built on its base task's curve);
:mod:`smqtool.trajectory.topp.path_dynamics` adds the dynamics along it.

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
* ``bspline``: s is the B-spline's own curve parameter u (uniform knots), parameter ``spline``
  (:mod:`smqtool.trajectory.tasks.bspline`; C^2, so no curvature jumps);
* ``sampled`` tasks: s = (t - t_0) / T, the CSV's own time normalised to
  [0, 1] (the curve the spline traces; where the CSV stands still, p' = 0 and
  the path does not move there);
* ``hover`` has no path (it cannot be retimed).

Differences to the paper: none (the paper does not parameterise paths).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.errors import TaskError
from smqtool.trajectory.tasks.bspline import build_bspline
from smqtool.trajectory.tasks.primitives import Kinematics, build_primitive
from smqtool.trajectory.tasks.spec import (
    BSplineSpec,
    CircleSpec,
    HoverSpec,
    LineSpec,
    RectangleSpec,
    TaskSpec,
    TimingSpec,
    WaypointsSpec,
)

FloatArray = NDArray[np.float64]

__all__ = ["PathCurve", "PathPoints", "path_curve"]

#: Offset [in s] for evaluating a primitive path just left of a point (the piece ending at a knot).
_LEFT = 1e-9


class Evaluable(Protocol):
    """A trajectory sampled in time (a primitive, a sampled CSV trajectory or a profile)."""

    def evaluate(self, t: ArrayLike) -> Kinematics:
        """Kinematics at times ``t`` (m,) [s]."""
        ...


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
class PathCurve:
    """The geometric path of a task, evaluable at s in [0, 1].

    Attributes
    ----------
    parameter : str
        ``arc-length`` (s = fraction of arc length), ``segments`` (waypoints:
        affine along each segment), ``spline`` (a B-spline's curve parameter) or ``time`` (s = (t - t_0)/T).
    scale : float
        Arc length L [m] for ``arc-length`` and ``spline``, the weighted length of
        ``segments`` [m], the task duration T [s] for ``time``.
    breaks : ndarray, shape (k,)
        Interior points s where the path must stop (waypoint corners); empty otherwise.
    knots : ndarray, shape (j,)
        Interior points s where the path's curvature jumps (e.g. where the
        rectangle's arcs meet its sides); the retiming puts grid points there
        so that no grid interval straddles a jump of a(s), b(s).
    """

    parameter: str
    scale: float
    breaks: FloatArray
    knots: FloatArray
    _trajectory: Evaluable | None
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


def path_curve(spec: TaskSpec, trajectory: Evaluable, start: float, duration: float) -> PathCurve:
    """The geometric path of a task (see the module docstring for the parameter).

    Parameters
    ----------
    spec : TaskSpec
        The task.
    trajectory : Evaluable
        Its evaluable motion (used for sampled and profile tasks: s = (t - start) / duration).
    start, duration : float
        The trajectory's start time and duration [s].

    Raises
    ------
    TaskError
        ``hover`` tasks (no path), or a path that does not move.
    """
    tr = spec.trajectory
    src = spec.source
    if isinstance(tr, HoverSpec):
        raise TaskError(src, "trajectory.primitive", "hover has no path to retime (nothing moves)")
    if isinstance(tr, LineSpec | CircleSpec | RectangleSpec):
        unit = replace(tr, duration=1.0, timing=TimingSpec("constant"))
        prim = build_primitive(unit, spec.attitude.ypr)
        k = prim.evaluate(np.array([0.5]))
        L = float(np.linalg.norm(k.velocity[0]))
        path = PathCurve("arc-length", L, np.zeros(0), np.zeros(0), prim, 0.0, 1.0)
        path = replace(path, knots=_curvature_jumps(path))
    elif isinstance(tr, WaypointsSpec):
        path = _segments_path(spec, tr)
    elif isinstance(tr, BSplineSpec):
        unit_b = build_bspline(replace(tr, duration=1.0, timing=TimingSpec("constant")), spec.attitude.ypr)
        d1 = unit_b.evaluate(np.linspace(0.0, 1.0, 2001)).velocity
        L = float(np.trapezoid(np.linalg.norm(d1, axis=1), dx=1.0 / 2000))
        path = PathCurve("spline", L, np.zeros(0), np.zeros(0), unit_b, 0.0, 1.0)
    else:
        path = PathCurve("time", duration, np.zeros(0), np.zeros(0), trajectory, start, duration)
    probe = path.evaluate(np.linspace(0.0, 1.0, 101))
    moves = np.ptp(probe.position, axis=0).max() + np.ptp(probe.ypr, axis=0).max()
    if not moves > 1e-9:
        raise TaskError(src, "trajectory", "the path does not move (nothing to retime)")
    return path


def _curvature_jumps(path: PathCurve, m: int = 20001) -> FloatArray:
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


def _segments_path(spec: TaskSpec, tr: WaypointsSpec) -> PathCurve:
    P = np.array([w.position for w in tr.points])
    A = np.array([w.ypr for w in tr.points])
    lengths = np.linalg.norm(np.diff(P, axis=0), axis=1) + np.linalg.norm(np.diff(A, axis=0), axis=1)
    keep = np.concatenate([[True], lengths > 1e-12])
    P, A = P[keep], A[keep]
    lengths = lengths[lengths > 1e-12]
    if lengths.size == 0:
        raise TaskError(spec.source, "trajectory.points", "the waypoints do not move (nothing to retime)")
    total = float(lengths.sum())
    knots = np.concatenate([[0.0], np.cumsum(lengths) / total])
    knots[-1] = 1.0
    return PathCurve("segments", total, knots[1:-1].copy(), np.zeros(0), None, 0.0, 1.0, knots, P, A)
