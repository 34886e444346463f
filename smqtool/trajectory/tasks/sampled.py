"""Sampled (CSV) trajectories and their smoothing differentiation.

CSV format: a header line naming the columns, then one row per sample
(``#`` starts a comment line)::

    t,north,east,down,yaw_deg,pitch_deg,roll_deg
    0.00,0.0,0.0,-1.5,0,0,0
    ...

``t`` [s] must be finite and strictly increasing (no duplicates, no step under 1e-9 of
the time span), and the flown duration (span x ``time_scale``) at least 1 ms;
``north, east, down`` [m] are the tracked point in F_W (NED). The three angle
columns [deg] (ZYX angles of R_d) are optional: all three or none; without
them the task file's attitude applies.

Differentiation (documented choice): every column is fitted with a quintic
smoothing spline (``scipy.interpolate.UnivariateSpline``, k = 5) with
smoothing factor ``s = m sigma^2`` -- FITPACK's criterion: the sum of squared
residuals does not exceed m sigma^2, sigma being the noise standard deviation
given in the task file (``position_noise_m``, ``attitude_noise_deg``). With
sigma = 0 the spline interpolates the samples. Derivatives (velocity,
acceleration, jerk; angle rates and accelerations) are the spline's analytic
derivatives, so they are consistent with each other. Yaw is unwrapped first.
A quintic spline is C^4, so acceleration and jerk are continuous.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import UnivariateSpline

from smqtool.errors import TaskError
from smqtool.io.schema import MAX_MAGNITUDE, MIN_DURATION
from smqtool.io.tables import read_csv_rows
from smqtool.trajectory.tasks.primitives import Kinematics
from smqtool.trajectory.tasks.spec import SampledSpec

FloatArray = NDArray[np.float64]

__all__ = ["CSV_POSITION", "CSV_ANGLES", "SampledTrajectory", "read_trajectory_csv", "build_sampled"]

CSV_POSITION = ("t", "north", "east", "down")
CSV_ANGLES = ("yaw_deg", "pitch_deg", "roll_deg")
_MIN_ROWS = 6  # a quintic spline needs k + 1 = 6 points
#: Smallest time step, relative to the CSV's time span: closer samples make the quintic spline's
#: knots nearly repeated, and its derivatives NaN (checked: steps of 1e-100 s among steps of 1 s).
_MIN_STEP = 1e-9


def read_trajectory_csv(path: Path) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    """Read and validate a trajectory CSV.

    Returns
    -------
    t : ndarray, shape (m,)
        [s], strictly increasing.
    position : ndarray, shape (m, 3)
        F_W (NED) [m].
    ypr : ndarray, shape (m, 3) or None
        [rad] when the angle columns are present.

    Raises
    ------
    TaskError
        ``FILE: row N, column: problem`` for every malformed input.
    """
    src = str(path)
    rows = read_csv_rows(path, TaskError, "CSV file")
    if not rows:
        raise TaskError(src, "", "empty CSV (needs a header line and samples)")
    hline, header = rows[0]
    names = [h.strip() for h in header]
    for need in CSV_POSITION:
        if need not in names:
            raise TaskError(src, f"line {hline}", f"header lacks column {need!r} (has: {', '.join(names)})")
    have_ang = [a in names for a in CSV_ANGLES]
    if any(have_ang) and not all(have_ang):
        raise TaskError(src, f"line {hline}", f"give all of {', '.join(CSV_ANGLES)} or none")
    known = set(CSV_POSITION) | set(CSV_ANGLES)
    for nm in names:
        if nm not in known:
            raise TaskError(src, f"line {hline}", f"unknown column {nm!r} (allowed: {', '.join(sorted(known))})")
    if len(set(names)) != len(names):
        raise TaskError(src, f"line {hline}", "duplicate column name")
    data = np.empty((len(rows) - 1, len(names)))
    for j, (line, r) in enumerate(rows[1:]):
        if len(r) != len(names):
            raise TaskError(src, f"line {line}", f"has {len(r)} fields, header has {len(names)}")
        for c, cell in enumerate(r):
            try:
                x = float(cell)
            except ValueError:
                raise TaskError(src, f"line {line}, {names[c]}", f"not a number: {cell.strip()!r}") from None
            if not math.isfinite(x):
                raise TaskError(src, f"line {line}, {names[c]}", f"must be finite, got {cell.strip()}")
            if abs(x) > MAX_MAGNITUDE:
                bound = f"[-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}]"
                raise TaskError(src, f"line {line}, {names[c]}", f"must be within {bound}, got {x:g}")
            data[j, c] = x
    if data.shape[0] < _MIN_ROWS:
        raise TaskError(src, "", f"needs at least {_MIN_ROWS} samples (quintic spline), got {data.shape[0]}")
    t = data[:, names.index("t")]
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        j = int(bad[0]) + 1
        line = rows[j + 1][0]
        what = "duplicate time" if dt[bad[0]] == 0 else "time goes backwards"
        raise TaskError(src, f"line {line}, t", f"{what} ({t[j - 1]:g} then {t[j]:g}); times must strictly increase")
    close = np.flatnonzero(dt < _MIN_STEP * (t[-1] - t[0]))
    if close.size:
        j = int(close[0]) + 1
        raise TaskError(
            src,
            f"line {rows[j + 1][0]}, t",
            f"{t[j]:g} s is {dt[close[0]]:.3g} s after the previous time, under {_MIN_STEP:g} of the "
            f"span {t[-1] - t[0]:.3g} s: the spline through such samples has no usable derivatives",
        )
    pos = data[:, [names.index(c) for c in CSV_POSITION[1:]]]
    ypr = np.radians(data[:, [names.index(c) for c in CSV_ANGLES]]) if all(have_ang) else None
    return t, pos, ypr


@dataclass(frozen=True)
class SampledTrajectory:
    """Smoothing-spline fit of a CSV trajectory, flown with time scale alpha (x(t / alpha)).

    Attributes
    ----------
    spec : SampledSpec
    t_samples : ndarray, shape (m,)
        The CSV times [s] (before time scaling).
    position_splines, angle_splines : tuple of UnivariateSpline
        One per column (north, east, down / yaw, pitch, roll).
    max_abs_roll : float
        Largest |roll| in the samples [rad] (for the rank-5 check).
    """

    spec: SampledSpec
    t_samples: FloatArray
    position_splines: tuple[UnivariateSpline, ...]
    angle_splines: tuple[UnivariateSpline, ...]
    constant_ypr: FloatArray
    max_abs_roll: float

    @property
    def start(self) -> float:
        """Start time alpha t_0 [s]."""
        return float(self.t_samples[0] * self.spec.time_scale)

    @property
    def duration(self) -> float:
        """Duration alpha (t_end - t_0) [s]."""
        return float((self.t_samples[-1] - self.t_samples[0]) * self.spec.time_scale)

    def evaluate(self, t: ArrayLike) -> Kinematics:
        """Sample at times ``t`` (m,) [s] (clipped to the sampled span)."""
        a = self.spec.time_scale
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        tau = np.clip(tt / a, self.t_samples[0], self.t_samples[-1])

        def cols(spl: tuple[UnivariateSpline, ...], order: int) -> FloatArray:
            return np.column_stack([s.derivative(order)(tau) if order else s(tau) for s in spl]) / a**order

        p = self.position_splines
        if self.angle_splines:
            ang, rate, acc = (cols(self.angle_splines, o) for o in range(3))
        else:
            ang = np.tile(self.constant_ypr, (tt.size, 1))
            rate = np.zeros((tt.size, 3))
            acc = np.zeros((tt.size, 3))
        return Kinematics(tt, cols(p, 0), cols(p, 1), cols(p, 2), cols(p, 3), ang, rate, acc)


def _fit(t: FloatArray, y: FloatArray, sigma: float) -> UnivariateSpline:
    return UnivariateSpline(t, y, k=5, s=float(t.size) * sigma**2)


def build_sampled(spec: SampledSpec, task_ypr: FloatArray, attitude_given: bool, task_source: str) -> SampledTrajectory:
    """Read the CSV of ``spec`` and fit the smoothing splines.

    Parameters
    ----------
    spec : SampledSpec
    task_ypr : ndarray, shape (3,)
        The task file's attitude [rad], used when the CSV has no angle columns.
    attitude_given : bool
        Whether the task file sets ``attitude`` (then the CSV must not).
    task_source : str
        Task file name for messages.

    Raises
    ------
    TaskError
        Malformed CSV; attitude given twice; a flown duration alpha (t_end - t_0) under
        ``MIN_DURATION`` [s] (one line naming the task file, the CSV and the duration, before
        any spline is fitted: FITPACK on such a span warned of overflows and failed later).
    """
    t, pos, ypr = read_trajectory_csv(spec.csv)
    span = float(t[-1] - t[0])
    flown = span * spec.time_scale
    if not flown >= MIN_DURATION:
        scale = "" if spec.time_scale == 1.0 else f" x time_scale {spec.time_scale:.3g}"
        raise TaskError(
            task_source,
            "trajectory",
            f"the sampled trajectory {spec.csv} lasts {flown:.3g} s (its t column spans {span:.3g} s{scale}), "
            f"too short: at least {MIN_DURATION:g} s",
        )
    if ypr is not None and attitude_given:
        raise TaskError(task_source, "attitude", f"given twice: the task file and the angle columns of {spec.csv}")
    psp = tuple(_fit(t, pos[:, c], spec.position_noise) for c in range(3))
    if ypr is not None:
        ypr = ypr.copy()
        ypr[:, 0] = np.unwrap(ypr[:, 0])
        if np.any(np.abs(ypr[:, 1]) >= math.radians(89.0)):
            raise TaskError(
                str(spec.csv), "pitch_deg", "must be within (-89, 89) deg (ZYX angles are singular at +-90)"
            )
        asp = tuple(_fit(t, ypr[:, c], spec.attitude_noise) for c in range(3))
        roll = float(np.max(np.abs(ypr[:, 2])))
    else:
        asp = ()
        roll = abs(float(task_ypr[2]))
    return SampledTrajectory(spec, t, psp, asp, np.asarray(task_ypr, dtype=float), roll)
