"""SO(3) helpers: the skew map S(.) of the paper, its inverse, exp/log, ZYX angles.

Notation follows the paper's nomenclature: ``S(w) v = w x v`` (``hat``) and
``vee`` is its inverse. Angles are radians here; degrees only live in files
and on the command line (docs/conventions.md, Section 1).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

__all__ = [
    "cross3",
    "hat",
    "vee",
    "vee3",
    "exp_so3",
    "rodrigues_coefficients",
    "log_so3",
    "log_so3_many",
    "rot_from_ypr",
    "ypr_from_rot",
]


def cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product of two 3-vectors, shape (3,); ~5x faster than ``np.cross`` on single vectors."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def vee3(W: FloatArray) -> FloatArray:
    """:func:`vee` of a single (3, 3) matrix, shape (3,) (fast path for control loops)."""
    return 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])


def hat(w: ArrayLike) -> FloatArray:
    """Skew-symmetric matrix S(w) with ``S(w) v = w x v`` (paper's nomenclature).

    Parameters
    ----------
    w : array_like, shape (..., 3)
        Vector(s) in any frame.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        S(w), in the same frame.
    """
    w = np.asarray(w, dtype=float)
    out = np.zeros(w.shape[:-1] + (3, 3))
    out[..., 0, 1] = -w[..., 2]
    out[..., 0, 2] = w[..., 1]
    out[..., 1, 0] = w[..., 2]
    out[..., 1, 2] = -w[..., 0]
    out[..., 2, 0] = -w[..., 1]
    out[..., 2, 1] = w[..., 0]
    return out


def vee(W: ArrayLike) -> FloatArray:
    """Inverse of :func:`hat` (the paper's ``(.)^vee``), taken on the skew part.

    Parameters
    ----------
    W : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    W = np.asarray(W, dtype=float)
    return 0.5 * np.stack(
        [W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0], W[..., 1, 0] - W[..., 0, 1]],
        axis=-1,
    )


def rodrigues_coefficients(th2: float) -> tuple[float, float]:
    """``(a, b)`` of Rodrigues' formula ``exp(S(w)) = I + a S(w) + b S(w)^2`` for ``th2 = |w|^2`` [rad^2].

    ``a = sin(th) / th``, ``b = (1 - cos(th)) / th^2``, replaced below |w| = 1e-6 by their Taylor
    expansions (to 4th order: orthogonal to rounding level). The one home of the formula: the
    compiled kernels use the same function jitted (:mod:`smqtool.geometry._nb`).
    """
    if th2 < 1e-12:
        return 1.0 - th2 / 6.0, 0.5 - th2 / 24.0
    th = np.sqrt(th2)
    return np.sin(th) / th, (1.0 - np.cos(th)) / th2


def exp_so3(w: ArrayLike) -> FloatArray:
    """Exponential map so(3) -> SO(3) (Rodrigues' formula), numerically safe at 0.

    Parameters
    ----------
    w : array_like, shape (3,)
        Rotation vector [rad].

    Returns
    -------
    ndarray, shape (3, 3)
    """
    w = np.asarray(w, dtype=float)
    W = hat(w)
    a, b = rodrigues_coefficients(float(w @ w))
    return np.eye(3) + a * W + b * (W @ W)


def log_so3(R: ArrayLike) -> FloatArray:
    """Logarithm SO(3) -> so(3) as a rotation vector [rad], angle in [0, pi].

    Parameters
    ----------
    R : array_like, shape (3, 3)

    Returns
    -------
    ndarray, shape (3,)
    """
    R = np.asarray(R, dtype=float)
    c = np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0)
    th = float(np.arccos(c))
    if th < 1e-6:
        return vee(R)
    if np.pi - th < 1e-4:
        # Near pi: axis from the symmetric part.
        A = 0.5 * (R + np.eye(3))
        k = int(np.argmax(np.diag(A)))
        axis = A[:, k] / np.sqrt(max(A[k, k], 1e-300))
        axis /= np.linalg.norm(axis)
        if vee(R) @ axis < 0:
            axis = -axis
        return th * axis
    return th / np.sin(th) * vee(R)


def rot_from_ypr(yaw: float, pitch: float, roll: float) -> FloatArray:
    """Rotation ``R = R_e3(yaw) R_e2(pitch) R_e1(roll)`` (paper, Section V-B, Appendix).

    Parameters
    ----------
    yaw, pitch, roll : float
        ZYX Euler angles [rad].

    Returns
    -------
    ndarray, shape (3, 3)
        Body-to-world rotation (NED).

    Notes
    -----
    Differences to the paper: the paper calls yaw ``phi`` and roll ``psi`` and
    uses ``phi`` for the joint range too; here the names are spelled out.
    """
    cy, sy = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    return np.array(
        [
            [cy * cp, -sy * cr + cy * sp * sr, sy * sr + cy * sp * cr],
            [sy * cp, cy * cr + sy * sp * sr, -cy * sr + sy * sp * cr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def ypr_from_rot(R: ArrayLike) -> FloatArray:
    """Inverse of :func:`rot_from_ypr`; pitch in [-pi/2, pi/2].

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)
        ``[yaw, pitch, roll]`` [rad].
    """
    R = np.asarray(R, dtype=float)
    pitch = np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0))
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    return np.stack([yaw, pitch, roll], axis=-1)


def log_so3_many(R: ArrayLike) -> FloatArray:
    """:func:`log_so3` over a stack of rotations, shape (m, 3, 3) -> (m, 3) [rad]."""
    R = np.asarray(R, dtype=float)
    return np.array([log_so3(Rk) for Rk in R]) if R.shape[0] < 8 else _log_many(R)


def _log_many(R: FloatArray) -> FloatArray:
    c = np.clip(0.5 * (np.trace(R, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
    th = np.arccos(c)
    v = vee(R)
    out = np.empty_like(v)
    small = th < 1e-6
    near_pi = np.pi - th < 1e-4
    mid = ~small & ~near_pi
    out[small] = v[small]
    out[mid] = (th[mid] / np.sin(th[mid]))[:, None] * v[mid]
    for k in np.flatnonzero(near_pi):
        out[k] = log_so3(R[k])
    return out
