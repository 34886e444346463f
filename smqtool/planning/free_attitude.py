"""``attitude: free``: the planner tilts the frame along the path, into the acceleration it flies.

Heuristic (documented, not optimal): from the level plan's exact profile, the tracked point's
acceleration a(u) (F_W) at each control point's Greville abscissa u_j = clip((j - 1) / nseg, 0, 1)
gives the direction b = (g e3 - a) / |g e3 - a| a multirotor would tilt its thrust axis to; the frame's
z axis is turned by the share kappa of the way towards it (b_kappa = normalise((1 - kappa) e3 + kappa b)),
yaw 0, as ZYX angles (roll = -asin(b_y), pitch = atan2(b_x, b_z)); the angles are smoothed by a
moving average over ``width`` control points (a fast tilt costs torque: unsmoothed, the tilt made
the rectangle 94 % slower), and the three control points at each end are level (the route starts and
ends at rest, level). The angles become the B-spline's angle control points
(:mod:`smqtool.trajectory.tasks.bspline`), and each candidate (kappa, width) of :data:`CANDIDATES` is
retimed exactly (rotational dynamics included); the fastest, if faster than level, is kept.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from smqtool.planning.spline_path import SplinePath
from smqtool.trajectory.tasks.task import Task
from smqtool.trajectory.topp.path_dynamics import geometric_path
from smqtool.trajectory.topp.reachability import ToppResult

FloatArray = NDArray[np.float64]

__all__ = ["CANDIDATES", "tilted_controls"]

#: (kappa, smoothing width in control points) tried, each retimed exactly on the coarse grid.
CANDIDATES = ((0.15, 9), (0.3, 15), (0.5, 15), (0.3, 21))


def tilted_controls(
    path: SplinePath, base: Task, profile: ToppResult, gravity: float, kappa: float, width: int
) -> FloatArray:
    """Control points (n, 6): the path's positions [m] and tilted ZYX angles [rad] (module docstring).

    Parameters
    ----------
    path : SplinePath
    base : Task
        The level B-spline base task of ``path``.
    profile : ToppResult
        Its exact time-optimal profile.
    gravity : float
        g [m/s^2].
    kappa : float
        Share of the full tilt, in [0, 1].
    width : int
        Moving-average width [control points].
    """
    C = path.control
    n = C.shape[0]
    u = np.clip((np.arange(n) - 1.0) / (n - 3), 0.0, 1.0)
    P = geometric_path(base).evaluate(u)
    sd = np.interp(u, profile.s, profile.sdot)
    k = np.clip(np.searchsorted(profile.s, u, side="right") - 1, 0, profile.sddot.size - 1)
    acc = P.d2 * (sd * sd)[:, None] + P.d1 * profile.sddot[k][:, None]
    e3 = np.array([0.0, 0.0, 1.0])
    b = e3 * gravity - acc
    b /= np.linalg.norm(b, axis=1)[:, None]
    bk = (1.0 - kappa) * e3 + kappa * b
    bk /= np.linalg.norm(bk, axis=1)[:, None]
    ang = np.column_stack([np.zeros(n), np.arctan2(bk[:, 0], bk[:, 2]), -np.arcsin(np.clip(bk[:, 1], -1.0, 1.0))])
    if width > 1:
        ker = np.ones(width) / width
        pad = width // 2
        ang = np.column_stack([np.convolve(np.pad(ang[:, c], pad, mode="edge"), ker, mode="valid") for c in range(3)])
    ang[:3] = 0.0
    ang[-3:] = 0.0
    return np.asarray(np.column_stack([C, ang]), dtype=float)
