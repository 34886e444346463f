"""Tasks flown along a base task's path with a stored speed profile (``primitive: profile``).

The time-optimal retiming (:mod:`smqtool.trajectory.topp.reachability`) gives s_dot at grid
points s_0 = 0 < ... < s_N = 1 with s_ddot constant on each interval (the
TOPP-RA discretisation). This module evaluates that motion exactly: at time t,
``s(t)``, ``s_dot(t)``, ``s_ddot(t)`` from the piecewise-quadratic time law and
the tracked point from the base task's geometric path,
``x = p(s)``, ``x_dot = p'(s) s_dot``, ``x_ddot = p''(s) s_dot^2 + p'(s) s_ddot``
(the same for the ZYX angles). No spline is fitted, so a profile that is
feasible between its grid points stays so in the task.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.errors import TaskError
from smqtool.io.schema import MIN_DURATION
from smqtool.io.tables import columns_csv_text, read_csv_rows
from smqtool.trajectory.tasks.path import PathCurve
from smqtool.trajectory.tasks.primitives import Kinematics
from smqtool.trajectory.tasks.spec import ProfileSpec

FloatArray = NDArray[np.float64]

__all__ = ["MAX_SDOT", "ProfileTrajectory", "build_profile", "profile_csv_text", "read_profile_csv"]

#: Largest path speed in a profile [1/s] (the whole path in a millisecond).
MAX_SDOT = 1.0e3


def read_profile_csv(path: Path) -> tuple[FloatArray, FloatArray]:
    """Read and validate a profile CSV (columns ``s, sdot``; ``#`` starts a comment line).

    Returns
    -------
    s, sdot : ndarray, shape (N+1,)
        Grid in [0, 1] and speeds [1/s].

    Raises
    ------
    TaskError
        ``FILE: line N: problem`` for malformed input.
    """
    src = str(path)
    rows = read_csv_rows(path, TaskError, "profile CSV")
    if not rows or [h.strip() for h in rows[0][1]] != ["s", "sdot"]:
        raise TaskError(src, "header", "must be exactly: s,sdot")
    vals = []
    for line, r in rows[1:]:
        if len(r) != 2:
            raise TaskError(src, f"line {line}", f"has {len(r)} fields, the header has 2")
        try:
            a, b = float(r[0]), float(r[1])
        except ValueError:
            raise TaskError(src, f"line {line}", f"not a number: {','.join(r)!r}") from None
        if not (math.isfinite(a) and math.isfinite(b)):
            raise TaskError(src, f"line {line}", "must be finite")
        if b > MAX_SDOT:
            raise TaskError(src, f"line {line}, sdot", f"must be <= {MAX_SDOT:g} [1/s], got {b:g}")
        if b < 0:
            raise TaskError(src, f"line {line}, sdot", f"must be >= 0, got {b:g}")
        vals.append((a, b))
    if len(vals) < 2:
        raise TaskError(src, "", "needs at least 2 grid points")
    s, sd = np.array(vals).T
    if abs(s[0]) > 1e-12 or abs(s[-1] - 1.0) > 1e-12 or np.any(np.diff(s) <= 0):
        raise TaskError(src, "s", "must increase strictly from 0 to 1")
    both = np.flatnonzero((sd[:-1] <= 0) & (sd[1:] <= 0))
    if both.size:
        k = int(both[0])
        raise TaskError(
            src,
            "sdot",
            f"is 0 at both ends of the interval [{s[k]:.6g}, {s[k + 1]:.6g}] (the motion would never cross it)",
        )
    return np.asarray(s, dtype=float), np.asarray(sd, dtype=float)


def profile_csv_text(s: FloatArray, sdot: FloatArray, header: str = "") -> str:
    """The CSV text of a profile (full precision), ``header`` lines first as ``#`` comments.

    Parameters
    ----------
    s, sdot : ndarray, shape (N+1,)
        Grid in [0, 1] and speeds [1/s].
    header : str
    """
    return columns_csv_text(("s", "sdot"), (s, sdot), header)


@dataclass(frozen=True)
class ProfileTrajectory:
    """Exact evaluation of a base path under a piecewise-constant-s_ddot profile.

    Attributes
    ----------
    spec : ProfileSpec
    path : PathCurve
        The base task's path.
    s, sdot : ndarray, shape (N+1,)
        Grid and speed [1/s] (as stored).
    sddot : ndarray, shape (N,)
        Constant per interval [1/s^2].
    t : ndarray, shape (N+1,)
        Grid times before time scaling [s], t[0] = 0.
    """

    spec: ProfileSpec
    path: PathCurve
    s: FloatArray
    sdot: FloatArray
    sddot: FloatArray
    t: FloatArray

    @property
    def start(self) -> float:
        """Start time [s] (0)."""
        return 0.0

    @property
    def duration(self) -> float:
        """alpha * t[-1] [s]."""
        return float(self.t[-1] * self.spec.time_scale)

    def evaluate(self, t: ArrayLike) -> Kinematics:
        """Sample at times ``t`` (m,) [s] (clipped to the span).

        The jerk is not needed by inverse dynamics or control and is returned as zeros.
        """
        a = self.spec.time_scale
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        tau = np.clip(tt / a, 0.0, self.t[-1])
        k = np.clip(np.searchsorted(self.t, tau, side="right") - 1, 0, self.s.size - 2)
        dt = tau - self.t[k]
        u = self.sddot[k]
        s = np.clip(self.s[k] + self.sdot[k] * dt + 0.5 * u * dt * dt, 0.0, 1.0)
        sd = np.maximum(self.sdot[k] + u * dt, 0.0) / a
        sdd = u / a**2
        # path derivatives from the interval's own side (curvature knots are grid points)
        P = self.path.evaluate(s, side="right")
        left = s >= self.s[k + 1] - 1e-15
        if np.any(left):
            PL = self.path.evaluate(s[left], side="left")
            for name in ("d1", "d2", "ypr_d1", "ypr_d2"):
                getattr(P, name)[left] = getattr(PL, name)
        v = P.d1 * sd[:, None]
        acc = P.d2 * (sd * sd)[:, None] + P.d1 * sdd[:, None]
        rate = P.ypr_d1 * sd[:, None]
        racc = P.ypr_d2 * (sd * sd)[:, None] + P.ypr_d1 * sdd[:, None]
        return Kinematics(tt, P.position, v, acc, np.zeros_like(acc), P.ypr, rate, racc)


def build_profile(spec: ProfileSpec, path: PathCurve, task_source: str = "") -> ProfileTrajectory:
    """Read the profile CSV; the motion runs along ``path``, the base task's geometric path.

    Parameters
    ----------
    spec : ProfileSpec
    path : PathCurve
        The path of ``spec.base`` (:func:`~smqtool.trajectory.tasks.path.path_curve`).
    task_source : str
        Task file name for messages.

    Raises
    ------
    TaskError
        A flown duration ``time_scale * t_end`` under ``MIN_DURATION`` [s] (one line naming the task
        file, the CSV and the duration, before any division by it), as for sampled tasks.
    """
    s, sd = read_profile_csv(spec.profile_csv)
    ds = np.diff(s)
    dt = 2.0 * ds / (sd[:-1] + sd[1:])
    t = np.concatenate([[0.0], np.cumsum(dt)])
    flown = float(t[-1]) * spec.time_scale
    if not flown >= MIN_DURATION:
        scale = "" if spec.time_scale == 1.0 else f" x time_scale {spec.time_scale:.3g}"
        raise TaskError(
            task_source or str(spec.profile_csv),
            "trajectory",
            f"the speed profile {spec.profile_csv} lasts {flown:.3g} s ({float(t[-1]):.3g} s{scale}), "
            f"too short: at least {MIN_DURATION:g} s",
        )
    sddot = (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * ds)
    return ProfileTrajectory(spec, path, s, sd, sddot, t)
