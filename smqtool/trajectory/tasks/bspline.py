"""Paths given as a uniform cubic B-spline (``primitive: bspline``), e.g. the paths of ``smqtool plan``.

Position: control points P_0 .. P_{n-1} (n >= 4) in F_W (NED) [m] read from a CSV
(columns ``north, east, down``); the curve has n - 3 segments on uniform knots,
parameter u in [0, 1]; on segment j with local parameter tau in [0, 1]

    p = (P_j (1-tau)^3 + P_{j+1} (3tau^3 - 6tau^2 + 4) + P_{j+2} (-3tau^3 + 3tau^2 + 3tau + 1)
         + P_{j+3} tau^3) / 6,

which is C^2 (position, velocity and acceleration continuous). The curve lies
in the convex hull of any 4 consecutive control points of its segment (the
property the planner's corridor constraints use).

Attitude: ``attitude_keys`` (u_k, R_k) with u increasing from 0 to 1, R_k from ZYX
angles. Between keys the attitude moves along the SO(3) geodesic,
R(u) = R_k exp(sigma(v) theta_k^), theta_k = log(R_k^T R_{k+1}), v the local
parameter and sigma the quintic smoothstep (zero rate and angular acceleration at every key).
The ZYX angles and their derivatives returned are those of this R(u) (body
rate omega = E(eta) eta_dot solved for eta_dot), so inverse dynamics sees the geodesic
motion exactly. Without keys the task's constant attitude applies.

Or the attitude is a B-spline too: the control CSV's optional columns ``yaw_deg, pitch_deg, roll_deg``
give the ZYX angles' control points on the same knots (C^2 angles; used by ``plan`` for ``attitude: free``).

Timing along the path: u = f(t) with the task's timing law (default minimum-jerk,
rest to rest) over ``duration_s``; a retiming (``primitive: profile``) replaces it.

Differences to the paper: none (the paper does not plan paths).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.errors import TaskError
from smqtool.geometry.so3 import log_so3, rot_from_ypr, ypr_from_rot
from smqtool.io.schema import MAX_MAGNITUDE
from smqtool.io.tables import columns_csv_text, read_csv_rows
from smqtool.trajectory.tasks.primitives import Kinematics, Timing, smoothstep
from smqtool.trajectory.tasks.spec import BSplineSpec

FloatArray = NDArray[np.float64]

__all__ = ["BSplineTrajectory", "build_bspline", "control_csv_text", "read_control_csv", "spline_points"]

_COLUMNS = ("north", "east", "down")
_ANGLE_COLUMNS = ("yaw_deg", "pitch_deg", "roll_deg")
#: Basis of the uniform cubic B-spline: row r = coefficient of tau^r, columns the 4 control points.
_BASIS = np.array([[1.0, 4.0, 1.0, 0.0], [-3.0, 0.0, 3.0, 0.0], [3.0, -6.0, 3.0, 0.0], [-1.0, 3.0, -3.0, 1.0]]) / 6.0


def read_control_csv(path: Path) -> FloatArray:
    """Read and validate a control-point CSV (``#`` comment lines).

    Columns ``north, east, down`` [m], optionally followed by ``yaw_deg, pitch_deg, roll_deg``
    (the attitude as a B-spline in the ZYX angles, on the same knots).

    Returns
    -------
    ndarray, shape (n, 3) or (n, 6)
        Control points, F_W (NED) [m], then the angles [rad] when given; n >= 4.

    Raises
    ------
    TaskError
        ``FILE: line N: problem`` for malformed input.
    """
    src = str(path)
    rows = read_csv_rows(path, TaskError, "control-point CSV")
    head = tuple(h.strip() for h in rows[0][1]) if rows else ()
    if head not in (_COLUMNS, _COLUMNS + _ANGLE_COLUMNS):
        raise TaskError(src, "header", f"must be exactly: {','.join(_COLUMNS)}[,{','.join(_ANGLE_COLUMNS)}]")
    w = len(head)
    out = []
    for line, r in rows[1:]:
        if len(r) != w:
            raise TaskError(src, f"line {line}", f"has {len(r)} fields, the header has {w}")
        try:
            v = [float(c) for c in r]
        except ValueError:
            raise TaskError(src, f"line {line}", f"not a number: {','.join(r)!r}") from None
        if not all(math.isfinite(x) and abs(x) <= MAX_MAGNITUDE for x in v):
            raise TaskError(src, f"line {line}", f"must be finite numbers within +-{MAX_MAGNITUDE:g}")
        if w == 6 and not (abs(v[4]) < 89.0 and abs(v[3]) <= 360.0 and abs(v[5]) <= 360.0):
            raise TaskError(src, f"line {line}", "angles: |pitch_deg| < 89 and |yaw_deg|, |roll_deg| <= 360")
        out.append(v)
    if len(out) < 4:
        raise TaskError(src, "", f"needs at least 4 control points (one cubic segment), got {len(out)}")
    P = np.asarray(out, dtype=float)
    if w == 6:
        P[:, 3:] = np.radians(P[:, 3:])
    return P


def control_csv_text(P: FloatArray, header: str = "") -> str:
    """The CSV text of control points ``P`` (n, 3) [m], or (n, 6) with angles [rad] (written in degrees)."""
    if P.shape[1] == 6:
        cols = tuple(P[:, c] for c in range(3)) + tuple(np.degrees(P[:, c]) for c in range(3, 6))
        return columns_csv_text(_COLUMNS + _ANGLE_COLUMNS, cols, header)
    return columns_csv_text(_COLUMNS, tuple(P[:, c] for c in range(3)), header)


def spline_points(P: FloatArray, u: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Position and its first three u-derivatives of the B-spline with control points ``P`` (n, 3).

    Parameters
    ----------
    P : ndarray, shape (n, 3)
    u : array_like, shape (m,)
        Curve parameter, clipped to [0, 1].

    Returns
    -------
    p, p_u, p_uu, p_uuu : ndarray, shape (m, 3)
        [m, m, m, m].
    """
    nseg = P.shape[0] - 3
    uu = np.clip(np.atleast_1d(np.asarray(u, dtype=float)), 0.0, 1.0) * nseg
    j = np.clip(np.floor(uu).astype(int), 0, nseg - 1)
    tau = uu - j
    ctrl = np.stack([P[j], P[j + 1], P[j + 2], P[j + 3]], axis=1)  # (m, 4, 3)
    coef = np.einsum("rc,mcd->mrd", _BASIS, ctrl)  # (m, 4 powers, 3)
    one = np.ones_like(tau)
    z = np.zeros_like(tau)
    pw = np.stack([one, tau, tau**2, tau**3], axis=1)
    d1 = np.stack([z, one, 2 * tau, 3 * tau**2], axis=1) * nseg
    d2 = np.stack([z, z, 2 * one, 6 * tau], axis=1) * nseg**2
    d3 = np.stack([z, z, z, 6 * one], axis=1) * nseg**3
    p, v, a, j = (np.asarray(np.einsum("mr,mrd->md", w, coef), dtype=float) for w in (pw, d1, d2, d3))
    return p, v, a, j


def _rate_terms(ypr: FloatArray, rate: FloatArray) -> tuple[FloatArray, FloatArray]:
    """E(eta) (m, 3, 3) with omega = E eta_dot (F_O), and the velocity-product part q of omega_dot."""
    p, r = ypr[:, 1], ypr[:, 2]
    cp, sp, cr, sr = np.cos(p), np.sin(p), np.cos(r), np.sin(r)
    z, o = np.zeros_like(p), np.ones_like(p)
    E = np.stack([np.stack([-sp, z, o], 1), np.stack([cp * sr, cr, z], 1), np.stack([cp * cr, -sr, z], 1)], 1)
    yd, pd, rd = rate[:, 0], rate[:, 1], rate[:, 2]
    q = np.column_stack(
        [
            -yd * pd * cp,
            -pd * rd * sr - yd * pd * sp * sr + yd * rd * cp * cr,
            -pd * rd * cr - yd * pd * sp * cr - yd * rd * cp * sr,
        ]
    )
    return E, q


@dataclass(frozen=True)
class _Keys:
    """Attitude keys: u (k,), R (k, 3, 3), theta (k-1, 3) body-frame geodesic steps, first angles (3,)."""

    u: FloatArray
    R: FloatArray
    theta: FloatArray
    ypr0: FloatArray

    def evaluate(self, u: FloatArray, ud: FloatArray, udd: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """ZYX angles and their time derivatives at u(t) with u_dot, u_ddot, each (m,)."""
        k = np.clip(np.searchsorted(self.u, u, side="right") - 1, 0, self.u.size - 2)
        h = self.u[k + 1] - self.u[k]
        v = np.clip((u - self.u[k]) / h, 0.0, 1.0)
        th = self.theta[k]
        s0, s1, s2 = smoothstep(v), smoothstep(v, 1) / h, smoothstep(v, 2) / h**2
        R = np.einsum("mij,mjk->mik", self.R[k], _exp_many(th * s0[:, None]))
        ypr = np.asarray(ypr_from_rot(R), dtype=float)
        ypr[:, 0] = _near(ypr[:, 0], self.ypr0[0])
        w = th * (s1 * ud)[:, None]
        wd = th * (s2 * ud * ud + s1 * udd)[:, None]
        E, _ = _rate_terms(ypr, np.zeros_like(ypr))
        rate = np.asarray(np.linalg.solve(E, w[:, :, None])[:, :, 0], dtype=float)
        _, q = _rate_terms(ypr, rate)
        acc = np.linalg.solve(E, (wd - q)[:, :, None])[:, :, 0]
        return ypr, np.asarray(rate, dtype=float), np.asarray(acc, dtype=float)


def _exp_many(w: FloatArray) -> FloatArray:
    """Rodrigues' formula over rotation vectors ``w`` (m, 3) [rad] -> (m, 3, 3) (series near 0)."""
    th2 = np.einsum("mi,mi->m", w, w)
    th = np.sqrt(th2)
    small = th2 < 1e-12
    safe = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - th2 / 24.0, (1.0 - np.cos(safe)) / np.where(small, 1.0, th2))
    W = np.zeros((w.shape[0], 3, 3))
    W[:, 0, 1], W[:, 0, 2], W[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    W[:, 1, 0], W[:, 2, 0], W[:, 2, 1] = w[:, 2], -w[:, 1], w[:, 0]
    return np.asarray(np.eye(3) + a[:, None, None] * W + b[:, None, None] * (W @ W), dtype=float)


def _near(yaw: FloatArray, ref: float) -> FloatArray:
    """Yaw shifted by multiples of 2 pi to within pi of ``ref`` (keys are within 180 deg of the first)."""
    return np.asarray(yaw - 2 * np.pi * np.round((yaw - ref) / (2 * np.pi)), dtype=float)


def _keys(spec: BSplineSpec) -> _Keys | None:
    if not spec.attitude_keys:
        return None
    u = np.array([k.u for k in spec.attitude_keys])
    R = np.array([rot_from_ypr(*k.ypr) for k in spec.attitude_keys])
    theta = np.array([log_so3(R[i].T @ R[i + 1]) for i in range(u.size - 1)])
    return _Keys(u, R, theta, np.asarray(spec.attitude_keys[0].ypr, dtype=float))


@dataclass(frozen=True)
class BSplineTrajectory:
    """A B-spline path flown with its timing law (see the module docstring).

    Attributes
    ----------
    spec : BSplineSpec
    control : ndarray, shape (n, 3) or (n, 6)
        Control points, F_W [m], and ZYX angles [rad] when the CSV gives them.
    ypr : ndarray, shape (3,)
        Constant attitude [rad] when the spec has no attitude keys.
    """

    spec: BSplineSpec
    control: FloatArray
    ypr: FloatArray
    keys: _Keys | None

    @property
    def start(self) -> float:
        """Start time [s] (0)."""
        return 0.0

    @property
    def duration(self) -> float:
        """Duration T [s]."""
        return float(self.spec.duration)

    def evaluate(self, t: ArrayLike) -> Kinematics:
        """Sample at times ``t`` (m,) [s], clipped to [0, T]."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        f, fd, fdd, fddd = Timing(self.spec.timing, self.spec.duration)(tt)
        p, d1, d2, d3 = spline_points(self.control[:, :3], f)
        a, b, c = fd[:, None], fdd[:, None], fddd[:, None]
        vel, acc = d1 * a, d2 * a**2 + d1 * b
        jerk = d3 * a**3 + 3 * d2 * a * b + d1 * c
        if self.control.shape[1] == 6:  # the attitude as a B-spline in the ZYX angles
            e, e1, e2, _ = spline_points(self.control[:, 3:], f)
            return Kinematics(tt, p, vel, acc, jerk, e, e1 * a, e2 * a**2 + e1 * b)
        if self.keys is None:
            ang = np.tile(self.ypr, (tt.size, 1))
            z = np.zeros_like(ang)
            return Kinematics(tt, p, vel, acc, jerk, ang, z, z.copy())
        ypr, rate, racc = self.keys.evaluate(f, fd, fdd)
        return Kinematics(tt, p, vel, acc, jerk, ypr, rate, racc)


def build_bspline(spec: BSplineSpec, ypr: ArrayLike) -> BSplineTrajectory:
    """Read the control points of ``spec`` and build the evaluable path (constant attitude ``ypr`` (3,) [rad])."""
    P = read_control_csv(spec.control_csv)
    if P.shape[1] == 6 and spec.attitude_keys:
        raise TaskError(str(spec.control_csv), "header", "angle columns and attitude_keys in the task: give one")
    return BSplineTrajectory(spec, P, np.asarray(ypr, dtype=float).reshape(3), _keys(spec))
