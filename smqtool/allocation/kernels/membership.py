"""Compiled (numba) membership of many wrenches: a cheap sufficient certificate, then the dual, in one pass.

For each row T_r of a batch, every candidate allocation ``Lambda_c + M_c (T0 - T_r)`` (a base
allocation ``Lambda_c`` of the base wrench T0 and a right inverse M_c of -B, so that each candidate
allocates T_r exactly: :mod:`smqtool.robust.membership`) is tried in turn; the first whose thrusts all
lie strictly inside their sectors (slack above a round-off tolerance) proves the row
(:data:`CERTIFIED`). A row no candidate proves is allocated by the dual (:func:`.dual.dual_one`, cold
start), whose status is the row's: OPTIMAL (inside), INFEASIBLE / TOO_LARGE (outside, certified), or
BOUNDARY / FAILED / INACCURATE (undecided: the Python wrapper hands those to the SOCP, or to its
caller). One call per batch, no Python work per row.

Data moves as the :class:`MemberData` record (``typing.NamedTuple``, built by
:func:`member_data`), the kernel's only input besides the batch.

Differences to the paper: none (the paper has no batch membership test).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.kernels.core import jit_kernel
from smqtool.allocation.kernels.dual import dual_one

FloatArray = NDArray[np.float64]

__all__ = ["CERTIFIED", "MemberData", "member_data", "member_rows"]

#: Row status: proved by a candidate of the cheap certificate (the dual's statuses are >= 0).
CERTIFIED = -1


class MemberData(NamedTuple):
    """What the kernel needs of a design.

    Attributes
    ----------
    p : ndarray, shape (n, 3)
        Joint axes (unit vectors, F_O).
    sin_phi, cos_phi : ndarray, shape (n,)
        Sine and cosine of each joint range.
    lbar : ndarray, shape (n,)
        Thrust bounds [N].
    slack_tol : ndarray, shape (n,)
        Slack a candidate's thrust must exceed to count as inside [N].
    D : ndarray
        The dual's packed data (:func:`.dual.dual_one`).
    n : int
        Number of quadrotors.
    tol, cert_tol : float
        The dual's residual and certificate tolerances.
    width : int
        Length of the dual's output row.
    """

    p: FloatArray
    sin_phi: FloatArray
    cos_phi: FloatArray
    lbar: FloatArray
    slack_tol: FloatArray
    D: FloatArray
    n: int
    tol: float
    cert_tol: float
    width: int


def member_data(
    p: FloatArray, phi: FloatArray, lbar: FloatArray, slack_tol: FloatArray, D: FloatArray, tol: float,
    cert_tol: float, width: int,
) -> MemberData:  # fmt: skip
    """The record (contiguous float64 arrays) from joint axes p (n, 3), ranges phi (n,) [rad], bounds lbar (n,) [N]."""
    f = np.ascontiguousarray
    return MemberData(
        f(p, dtype=float), f(np.sin(phi), dtype=float), f(np.cos(phi), dtype=float), f(lbar, dtype=float),
        f(slack_tol, dtype=float), f(D, dtype=float), int(p.shape[0]), float(tol), float(cert_tol), int(width),
    )  # fmt: skip


@jit_kernel
def _inside(base: np.ndarray, M: np.ndarray, d: np.ndarray, rec: MemberData) -> bool:
    """Every thrust of ``base + M d`` (3n,) strictly inside its sector (slack above ``rec.slack_tol``)."""
    for i in range(rec.n):
        lx, ly, lz = base[3 * i], base[3 * i + 1], base[3 * i + 2]
        for j in range(6):
            lx += M[3 * i, j] * d[j]
            ly += M[3 * i + 1, j] * d[j]
            lz += M[3 * i + 2, j] * d[j]
        n2 = lx * lx + ly * ly + lz * lz
        nrm = math.sqrt(n2)
        ax = lx * rec.p[i, 0] + ly * rec.p[i, 1] + lz * rec.p[i, 2]
        perp = math.sqrt(max(n2 - ax * ax, 0.0))
        cone = ax * rec.sin_phi[i] - perp * rec.cos_phi[i]
        if not (min(cone, rec.lbar[i] - nrm) > rec.slack_tol[i]):
            return False
    return True


@jit_kernel
def member_rows(
    T: np.ndarray,
    group: np.ndarray,
    T0: np.ndarray,
    bases: np.ndarray,
    Ms: np.ndarray,
    count: np.ndarray,
    rec: MemberData,
    status: np.ndarray,
) -> None:
    """Status of every row of T (m, 6) [N, N m] (module docstring) into ``status`` (m,) int64.

    Row r belongs to group ``group[r]``; group g has the base wrench ``T0[g]`` (6,) and ``count[g]``
    candidates ``bases[g, c]`` (3n,) [N] and ``Ms[g, c]`` (3n, 6), tried in order (0: the dual on every row).
    """
    d = np.empty(6)
    out = np.empty(rec.width)
    for r in range(T.shape[0]):
        g = group[r]
        for j in range(6):
            d[j] = T0[g, j] - T[r, j]
        done = False
        for c in range(count[g]):
            if _inside(bases[g, c], Ms[g, c], d, rec):
                done = True
                break
        if done:
            status[r] = CERTIFIED
        else:
            status[r] = dual_one(T[r], rec.D, rec.n, rec.tol, rec.cert_tol, False, out)
