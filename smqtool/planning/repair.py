"""Certification of the planned task and its repair: local slow-downs where a check fails, then uniform scaling.

The written task is certified as ``certify-trajectory`` does (RATE samples per second plus its
between-sample check, 4x denser and >= 200 Hz). A route's ``max_angular_rate`` first caps s_dot at
every grid point (omega = w_s s_dot, :func:`rate_cap`). Where a sample or a dense point fails, or the
body rate still exceeds the limit on a 1 kHz grid, the path speed s_dot is lowered at the grid
points within WINDOW (in s) of it by the factor SLOW (the repaired profile is again
piecewise-constant in s_ddot, so the motion stays exact), and the task is written and certified
again, at most ROUNDS times. If it still fails, the existing uniform time scaling
(:func:`~smqtool.trajectory.time_scaling.time_scale`) gives the factor alpha that certifies it
(raised by the largest local slow-down, at least 1 %, should the scaled task, sampled at RATE on
its longer duration, still fail; at most UNIFORM_ROUNDS times).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from smqtool.limits import DEFAULT_RATE
from smqtool.model.platform import Platform
from smqtool.planning.route import RouteSpec
from smqtool.planning.task_files import write_planned
from smqtool.robust.certify import RobustCertification, robust_certify
from smqtool.robust.spec import Uncertainty
from smqtool.trajectory.certify import Certification, certify
from smqtool.trajectory.feasibility import actuated_wrench, dense_times, feasible_flags
from smqtool.trajectory.inverse_dynamics import attitude_kinematics
from smqtool.trajectory.status import ScaleStatus
from smqtool.trajectory.tasks.profile import ProfileTrajectory
from smqtool.trajectory.tasks.task import Task
from smqtool.trajectory.time_scaling import time_scale
from smqtool.trajectory.topp.path_dynamics import geometric_path

FloatArray = NDArray[np.float64]

__all__ = ["RATE", "Repaired", "certify_and_repair", "peak_rate", "rate_cap"]

#: Certification rate [Hz] (certify-trajectory's default).
RATE = DEFAULT_RATE
ROUNDS = 8
#: Uniform slow-downs tried after the local rounds (alpha up by the largest local slow-down, >= 1 %, each).
UNIFORM_ROUNDS = 4
SLOW = 0.93
WINDOW = 0.02


@dataclass(frozen=True)
class Repaired:
    """The certified (or best) planned task.

    Attributes
    ----------
    task : Task
    certification : Certification
    local_rounds : int
        Local slow-down rounds applied.
    alpha : float
        Uniform time scale applied after them (1: none; the nominal time scale: with an uncertainty
        set the robust certificate then decides).
    robust : RobustCertification or None
        The robust certificate of the task (None without an uncertainty set).
    """

    task: Task
    certification: Certification
    local_rounds: int
    alpha: float
    robust: RobustCertification | None = None


def _failing_times(platform: Platform, task: Task, cert: Certification, max_rate: float | None) -> FloatArray:
    """Times [s] where the task fails a check: samples, dense points, body rate above ``max_rate``."""
    t = [cert.t[~cert.feasible]]
    if cert.dense_infeasible:
        dense = dense_times(task, cert.t)
        if dense is not None:
            ok = feasible_flags(platform, actuated_wrench(platform, task, dense), "auto")
            t.append(dense[~ok])
    if max_rate is not None:
        t.append(_rate_excess(task, max_rate))
    return np.concatenate(t)


def _rate_excess(task: Task, max_rate: float) -> FloatArray:
    """Times [s] (on a 1 kHz grid) where the body rate exceeds ``max_rate`` [rad/s]."""
    tt = np.linspace(0.0, task.duration, int(np.ceil(task.duration * 1000.0)) + 1)
    k = task.kinematics(tt)
    _, w, _ = attitude_kinematics(k.ypr, k.ypr_rate, k.ypr_acc)
    return np.asarray(tt[np.linalg.norm(w, axis=1) > max_rate], dtype=float)


def rate_cap(base: Task, s: FloatArray, max_rate: float) -> FloatArray:
    """Largest s_dot [1/s] at the grid ``s`` (N+1,) with body rate |w_s(s)| s_dot <= 0.999 ``max_rate`` [rad/s].

    omega = w_s s_dot (docs/conventions.md §7.4), w_s from the base path's angles; inf where the attitude is constant.
    """
    P = geometric_path(base).evaluate(s)
    _, w1, _ = attitude_kinematics(P.ypr, P.ypr_d1, P.ypr_d2)
    n = np.linalg.norm(w1, axis=1)
    return np.asarray(np.where(n > 1e-12, 0.999 * max_rate / np.maximum(n, 1e-300), np.inf), dtype=float)


def peak_rate(task: Task) -> float:
    """Largest body rate |omega| [rad/s] on a 1 kHz grid."""
    tt = np.linspace(0.0, task.duration, int(np.ceil(task.duration * 1000.0)) + 1)
    k = task.kinematics(tt)
    _, w, _ = attitude_kinematics(k.ypr, k.ypr_rate, k.ypr_acc)
    return float(np.linalg.norm(w, axis=1).max())


def _s_at(tr: ProfileTrajectory, times: FloatArray) -> FloatArray:
    """Path parameter s at times ``times`` (m,) [s] of a profile task."""
    tau = np.clip(times / tr.spec.time_scale, 0.0, tr.t[-1])
    k = np.clip(np.searchsorted(tr.t, tau, side="right") - 1, 0, tr.s.size - 2)
    dt = tau - tr.t[k]
    return np.asarray(tr.s[k] + tr.sdot[k] * dt + 0.5 * tr.sddot[k] * dt * dt, dtype=float)


def _robust(platform: Platform, task: Task, u: Uncertainty | None) -> RobustCertification | None:
    return None if u is None else robust_certify(platform, task, u, rate=RATE)


def certify_and_repair(
    platform: Platform,
    route: RouteSpec,
    base: Task,
    profile: tuple[FloatArray, FloatArray],
    folder: Path,
    header: str,
    uncertainty: Uncertainty | None = None,
) -> Repaired:
    """Write, certify and (where needed) repair the planned task (module docstring).

    Parameters
    ----------
    platform : Platform
    route : RouteSpec
    base : Task
        The B-spline base task.
    profile : (ndarray, ndarray), shapes (N+1,)
        The time-optimal profile: grid s and s_dot [1/s].
    folder : Path
    header : str
        Comment lines of the written files.
    uncertainty : Uncertainty, optional
        Also certify robustly; the robust witness's time counts as a failing time.
    """
    s, sd = profile[0], profile[1].copy()
    rate = route.limits.max_angular_rate
    if rate is not None:
        sd = np.minimum(sd, rate_cap(base, s, rate))
    for rounds in range(ROUNDS + 1):
        task = write_planned(route, base, s, sd, folder, header)
        cert = certify(platform, task, rate=RATE)
        bad = _failing_times(platform, task, cert, rate)
        rob = _robust(platform, task, uncertainty) if bad.size == 0 else None
        if rob is not None and rob.witness is not None:
            bad = np.array([rob.witness.time_s])
        if bad.size == 0:
            return Repaired(task, cert, rounds, 1.0, rob)
        if rounds == ROUNDS:
            break
        assert isinstance(task.trajectory, ProfileTrajectory)
        sb = _s_at(task.trajectory, bad)
        near = np.min(np.abs(s[:, None] - sb[None, :]), axis=1) <= WINDOW
        sd = np.where(near, sd * SLOW, sd)
    ts = time_scale(platform, task, rate=RATE)
    alpha = ts.alpha if ts.status is ScaleStatus.SCALED and ts.alpha > 1.0 else 1.0
    if rate is not None:
        alpha = max(alpha, 1.001 * peak_rate(task) / rate)
    for _ in range(UNIFORM_ROUNDS):  # the scaled task has more samples at RATE than the one alpha was found on
        task = write_planned(route, base, s, sd, folder, header, time_scale=alpha)
        cert = certify(platform, task, rate=RATE)
        if cert.certified:
            break
        alpha *= max(1.01, 1.01 * float(np.max(cert.slowdown[np.isfinite(cert.slowdown)], initial=1.0)))
    return Repaired(task, cert, ROUNDS, alpha, _robust(platform, task, uncertainty))
