"""Actuation analysis of B(d): rank, conditioning, Proposition 1, null spaces (Section III-A)."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # platform.py caches the analysis, so it imports this module
    from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["RANK_RTOL", "COLLINEAR_RTOL", "ActuationAnalysis", "analyse_actuation"]

#: A singular value of B counts towards the rank when it exceeds RANK_RTOL * sigma_max.
RANK_RTOL = 1e-9
#: Three points are collinear when |(d2-d1) x (d3-d1)| <= COLLINEAR_RTOL * (max pairwise distance)^2.
COLLINEAR_RTOL = 1e-9


@dataclass(frozen=True)
class ActuationAnalysis:
    """What B(d) tells about the platform's actuation.

    Attributes
    ----------
    singular_values : ndarray, shape (6,)
        Singular values of B(d), descending (zeros padded when 3n < 6).
    rank : int
        Numerical rank with tolerance :data:`RANK_RTOL` relative to sigma_max.
    condition_number : float
        sigma_max / sigma_min over the non-zero singular values (rank-restricted).
    noncollinear_triple : tuple of int or None
        Indices (0-based) of the best-conditioned non-collinear triple
        (Proposition 1, Eq. (14)), or None when all points are collinear.
    line_point, line_direction : ndarray, shape (3,) or None
        When all attachment points are collinear: a point on the line and its
        unit direction, frame F_O [m]. None otherwise.
    internal_forces : ndarray, shape (3n, 3n - rank)
        Orthonormal basis Z of null(B): internal forces that produce no wrench.
    unactuated : ndarray, shape (6, 6 - rank)
        Orthonormal basis of null(B^T): wrench directions no allocation produces.
    unactuated_axis : ndarray, shape (3,) or None
        For rank 5 with collinear points: unit axis (F_O) of the unactuated
        rotation, the line direction (Eq. (16)). None when rank is 6.
    """

    singular_values: FloatArray
    rank: int
    condition_number: float
    noncollinear_triple: tuple[int, int, int] | None
    line_point: FloatArray | None
    line_direction: FloatArray | None
    internal_forces: FloatArray
    unactuated: FloatArray
    unactuated_axis: FloatArray | None

    @property
    def fully_actuated(self) -> bool:
        """True when rank(B) = 6, i.e. full actuation in SE(3) (Eq. (13))."""
        return self.rank == 6

    @property
    def actuation_class(self) -> str:
        """Human-readable class: 'full SE(3)' or '5-DOF: rotation about <axis> unactuated'."""
        if self.rank == 6:
            return "full SE(3)"
        if self.rank == 5 and self.unactuated_axis is not None:
            a = self.unactuated_axis
            return f"5-DOF: rotation about [{a[0]:+.3f}, {a[1]:+.3f}, {a[2]:+.3f}] (F_O) unactuated"
        return f"{self.rank}-DOF: {6 - self.rank} wrench directions unactuated"


def _collinear_line(d: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Best-fit line through points d, shape (n, 3): (point, unit direction)."""
    c = d.mean(axis=0)
    if d.shape[0] == 1:
        return c, np.array([1.0, 0.0, 0.0])
    _, _, Vt = np.linalg.svd(d - c)
    u = Vt[0]
    # Deterministic sign: largest component positive.
    if u[int(np.argmax(np.abs(u)))] < 0:
        u = -u
    return c, u


def analyse_actuation(platform: Platform) -> ActuationAnalysis:
    """Analyse B(d) of a platform: rank, Proposition 1, null(B), null(B^T).

    Parameters
    ----------
    platform : Platform

    Returns
    -------
    ActuationAnalysis

    Notes
    -----
    ``Platform.actuation`` caches this for a platform; call sites use that.
    """
    B = platform.B
    U, s, Vt = np.linalg.svd(B, full_matrices=True)
    sv = np.zeros(6)
    sv[: s.size] = s
    rank = int(np.sum(s > RANK_RTOL * s[0]))
    cond = float(s[0] / s[rank - 1])
    Z = Vt[rank:].T.copy()
    N = U[:, rank:].copy()

    d = platform.d
    n = platform.n
    scale = max(float(np.max(np.linalg.norm(d[:, None] - d[None], axis=2))), 1e-12)
    best: tuple[int, int, int] | None = None
    best_area = COLLINEAR_RTOL * scale**2
    for i, j, k in itertools.combinations(range(n), 3):
        area = float(np.linalg.norm(np.cross(d[j] - d[i], d[k] - d[i])))
        if area > best_area:
            best, best_area = (i, j, k), area
    line_point = line_dir = axis = None
    if best is None:
        line_point, line_dir = _collinear_line(d)
        if rank == 5:
            axis = line_dir
    return ActuationAnalysis(
        singular_values=sv,
        rank=rank,
        condition_number=cond,
        noncollinear_triple=best,
        line_point=line_point,
        line_direction=line_dir,
        internal_forces=Z,
        unactuated=N,
        unactuated_axis=axis,
    )
