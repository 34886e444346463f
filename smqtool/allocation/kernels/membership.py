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

from smqtool.allocation.kernels.core import OPTIMAL, jit_kernel
from smqtool.allocation.kernels.dual import dual_one

FloatArray = NDArray[np.float64]

__all__ = ["CERTIFIED", "SKIPPED", "MemberData", "member_data", "member_rows"]

#: Row status: proved by a candidate of the cheap certificate (the dual's statuses are >= 0).
CERTIFIED = -1
#: Row status: not examined (its block already has a row that is not inside).
SKIPPED = -2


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
    B : ndarray, shape (6, 3n)
        ``-B Lambda`` is the wrench of thrusts Lambda (F_O at x_c).
    Bp : ndarray, shape (3n, 6)
        Pseudo-inverse of B (zeros when B has rank < 6: no candidates then).
    NNt : ndarray, shape (3n, 3n)
        Projector onto null(B).
    Lc : ndarray, shape (3n,)
        Every thrust at half its bound along its joint axis [N].
    alphas : ndarray, shape (a,)
        Steps along null(B) from the base allocation towards Lc (the first 0).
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
    B: FloatArray
    Bp: FloatArray
    NNt: FloatArray
    Lc: FloatArray
    alphas: FloatArray


def member_data(
    p: FloatArray, phi: FloatArray, lbar: FloatArray, slack_tol: FloatArray, D: FloatArray, tol: float,
    cert_tol: float, width: int, B: FloatArray, Bp: FloatArray, NNt: FloatArray, Lc: FloatArray, alphas: FloatArray,
) -> MemberData:  # fmt: skip
    """The record (contiguous float64 arrays) from joint axes p (n, 3), ranges phi (n,) [rad], bounds lbar (n,) [N]."""
    f = np.ascontiguousarray
    return MemberData(
        f(p, dtype=float), f(np.sin(phi), dtype=float), f(np.cos(phi), dtype=float), f(lbar, dtype=float),
        f(slack_tol, dtype=float), f(D, dtype=float), int(p.shape[0]), float(tol), float(cert_tol), int(width),
        f(B, dtype=float), f(Bp, dtype=float), f(NNt, dtype=float), f(Lc, dtype=float), f(alphas, dtype=float),
    )  # fmt: skip


@jit_kernel
def _slack(L: np.ndarray, i: int, rec: MemberData) -> float:
    """Distance of thrust i of L (3n,) to the boundary of its sector [N] (inside: > 0)."""
    lx, ly, lz = L[3 * i], L[3 * i + 1], L[3 * i + 2]
    n2 = lx * lx + ly * ly + lz * lz
    ax = lx * rec.p[i, 0] + ly * rec.p[i, 1] + lz * rec.p[i, 2]
    perp = math.sqrt(max(n2 - ax * ax, 0.0))
    return min(ax * rec.sin_phi[i] - perp * rec.cos_phi[i], rec.lbar[i] - math.sqrt(n2))


@jit_kernel
def _weighted_inverse(La: np.ndarray, rec: MemberData, M: np.ndarray) -> bool:
    """``M = Wt B^T (B Wt B^T)^-1`` (3n, 6), ``Wt = diag(rho_i^2 I3)``, rho_i the slack of La's thrust i (at
    least 0): B M = I, each thrust moved in proportion to its slack. False (M unusable) when ``B Wt B^T`` is not
    positive definite or its Cholesky factor is ill-conditioned (B M = I would not hold to round-off)."""
    n3 = 3 * rec.n
    w = np.empty(n3)
    for i in range(rec.n):
        r = max(_slack(La, i, rec), 0.0)
        w[3 * i] = w[3 * i + 1] = w[3 * i + 2] = r * r
    C = np.zeros((6, 6))
    for a in range(6):
        for b in range(a + 1):
            acc = 0.0
            for q in range(n3):
                acc += rec.B[a, q] * w[q] * rec.B[b, q]
            for k in range(b):
                acc -= C[a, k] * C[b, k]
            if a == b:
                if not acc > 0.0:
                    return False
                C[a, a] = math.sqrt(acc)
            else:
                C[a, b] = acc / C[b, b]
    dmin, dmax = C[0, 0], C[0, 0]
    for a in range(1, 6):
        dmin, dmax = min(dmin, C[a, a]), max(dmax, C[a, a])
    if dmin <= 1e-6 * dmax:
        return False
    y = np.empty(6)
    for q in range(n3):  # column q of G^-1 B Wt = row q of M
        for a in range(6):
            acc = rec.B[a, q] * w[q]
            for k in range(a):
                acc -= C[a, k] * y[k]
            y[a] = acc / C[a, a]
        for a in range(5, -1, -1):
            acc = y[a]
            for k in range(a + 1, 6):
                acc -= C[k, a] * M[q, k]
            M[q, a] = acc / C[a, a]
    return True


@jit_kernel
def _candidates(T0: np.ndarray, rec: MemberData, bases: np.ndarray, Ms: np.ndarray, out: np.ndarray) -> int:
    """The certificate's candidates for base wrench T0 (6,) into bases (c, 3n), Ms (c, 3n, 6); returns c.

    :func:`smqtool.robust.membership._candidates` compiled: the dual's allocation of T0 (none when it is not
    OPTIMAL), corrected so that ``-B L0 = T0`` to round-off, moved along null(B) by every alpha; the
    first candidate is L0 with the pseudo-inverse, then at each alpha the pseudo-inverse (but at 0) and
    the slack-weighted inverse (where usable).
    """
    n3 = 3 * rec.n
    if dual_one(T0, rec.D, rec.n, rec.tol, rec.cert_tol, False, out) != OPTIMAL:
        return 0
    L0 = out[:n3].copy()
    r = np.empty(6)
    for a in range(6):
        acc = -T0[a]
        for q in range(n3):
            acc -= rec.B[a, q] * L0[q]
        r[a] = acc
    L0 = L0 + rec.Bp @ r
    move = rec.NNt @ (rec.Lc - L0)
    bases[0] = L0
    Ms[0] = rec.Bp
    c = 1
    for j in range(rec.alphas.size):
        La = L0 + rec.alphas[j] * move
        if j > 0:
            bases[c] = La
            Ms[c] = rec.Bp
            c += 1
        if _weighted_inverse(La, rec, Ms[c]):
            bases[c] = La
            c += 1
    return c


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
    cheap: np.ndarray,
    block: int,
    rec: MemberData,
    status: np.ndarray,
) -> None:
    """Status of every row of T (m, 6) [N, N m] (module docstring) into ``status`` (m,) int64.

    Row r belongs to group ``group[r]``; group g has the base wrench ``T0[g]`` (6,), and the certificate's
    candidates (:func:`_candidates`) where ``cheap[g]`` (else the dual on every row of the group). With
    ``block`` > 0 the rows come in consecutive blocks of that many, of which only "all inside" matters:
    after a row of a block that is not inside, the block's remaining rows get :data:`SKIPPED`.
    """
    n3 = 3 * rec.n
    G, c = T0.shape[0], 2 * rec.alphas.size
    bases = np.zeros((G, c, n3))
    Ms = np.zeros((G, c, n3, 6))
    count = np.zeros(G, dtype=np.int64)
    out = np.empty(rec.width)
    for g in range(G):
        if cheap[g]:
            count[g] = _candidates(T0[g], rec, bases[g], Ms[g], out)
    d = np.empty(6)
    failed = -1  # the block with a row not inside
    for r in range(T.shape[0]):
        if block > 0 and r // block == failed:
            status[r] = SKIPPED
            continue
        g = group[r]
        for j in range(6):
            d[j] = T0[g, j] - T[r, j]
        done = False
        for k in range(count[g]):
            if _inside(bases[g, k], Ms[g, k], d, rec):
                done = True
                break
        if done:
            status[r] = CERTIFIED
        else:
            status[r] = dual_one(T[r], rec.D, rec.n, rec.tol, rec.cert_tol, False, out)
            if block > 0 and status[r] != OPTIMAL:
                failed = r // block
