"""Compiled (numba) S2Q closed form (Section V-C, Eqs. (44)-(45)): one wrench, a batch.

Notation in :mod:`smqtool.allocation.closed_form`. Output row: the layout of
:mod:`smqtool.allocation.kernels.layout` for n = 2, with the block
``gamma (or the infeasibility reason: 1 empty interval, 2 c_i not real) | lo (or i) |
hi (or a_i^2 / b_i^2) | w_b1``. Status codes (:mod:`smqtool.allocation.kernels.core`):
OPTIMAL, INFEASIBLE, OUT_OF_RANGE (unactuated component |w_b1| > range_atol),
TOO_LARGE (beyond any possible thrust, checked first so that no square overflows)
and INACCURATE (an answer that missed the tolerances of ``finish_row``).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from smqtool.allocation.kernels.core import (
    INACCURATE,
    INFEASIBLE,
    OPTIMAL,
    OUT_OF_RANGE,
    TOO_LARGE,
    beyond_thrust,
    clear_row,
    finish_row,
    jit_kernel,
    jit_parallel,
)
from smqtool.allocation.kernels.layout import CF_EXTRA, extra_at, width

__all__ = ["CF_WIDTH", "cf_many", "cf_one"]

#: Row length of the closed form (n = 2).
CF_WIDTH = int(width.py_func(2, CF_EXTRA))


@jit_kernel
def cf_one(
    U: np.ndarray,
    geo: np.ndarray,
    lim: np.ndarray,
    ell: float,
    out: np.ndarray,
) -> int:
    """Closed-form allocation of one wrench U (6,) [N, N m]; returns the status.

    ``geo`` (10, 3) stacks R (3 rows), d (2), p (2), p in F_b (2) and ``[range_atol [N m] (the
    tolerance on the unactuated component), fmax [N], tmax [N m] (the bounds of
    :func:`~smqtool.allocation.kernels.core.beyond_thrust`)]``; ``lim`` (4, 2) stacks cos phi_i,
    cos^2 phi_i, lambda_bar_i [N], phi_i [rad]; ``ell`` = |d_2 - d_1| [m]; ``out`` (CF_WIDTH,)
    receives the row. About 85 lines long: one straight-line formula, kept in one piece.
    """
    R = geo[0:3]
    d = geo[3:5]
    p = geo[5:7]
    pb = geo[7:9]
    range_atol, fmax, tmax = geo[9, 0], geo[9, 1], geo[9, 2]
    c = lim[0]
    c2 = lim[1]
    lbar = lim[2]
    phi = lim[3]
    e = extra_at(2)
    for r in range(out.shape[0]):
        out[r] = 0.0
    if beyond_thrust(U, fmax, tmax):
        clear_row(2, out)
        return TOO_LARGE
    uf0, uf1, uf2 = U[0], U[1], U[2]
    # Sigma = -u_f ; w = -u_tau + d1 x u_f
    S = (-uf0, -uf1, -uf2)
    w = (
        -U[3] + d[0, 1] * uf2 - d[0, 2] * uf1,
        -U[4] + d[0, 2] * uf0 - d[0, 0] * uf2,
        -U[5] + d[0, 0] * uf1 - d[0, 1] * uf0,
    )
    Sb = np.empty(3)
    wb = np.empty(3)
    for r in range(3):
        Sb[r] = R[r, 0] * S[0] + R[r, 1] * S[1] + R[r, 2] * S[2]
        wb[r] = R[r, 0] * w[0] + R[r, 1] * w[1] + R[r, 2] * w[2]
    out[e + 3] = wb[0]
    if abs(wb[0]) > range_atol:
        clear_row(2, out)
        return OUT_OF_RANGE
    y = (Sb[1] - wb[2] / ell, wb[2] / ell)
    z = (Sb[2] + wb[1] / ell, -wb[1] / ell)
    sig = Sb[0]
    ci = np.empty(2)
    for i in range(2):
        pl = pb[i, 1] * y[i] + pb[i, 2] * z[i]
        perp2 = y[i] * y[i] + z[i] * z[i]
        a2 = pl * pl / c2[i] - perp2
        b2 = lbar[i] * lbar[i] - perp2
        m2 = min(a2, b2)
        if pl < 0.0 or m2 < 0.0:
            clear_row(2, out)
            out[e] = 2.0
            out[e + 1] = i
            out[e + 2] = m2 if pl >= 0.0 else -np.inf
            return INFEASIBLE
        ci[i] = np.sqrt(m2)
    lo = max(-ci[0] - 0.5 * sig, 0.5 * sig - ci[1])
    hi = min(ci[0] - 0.5 * sig, 0.5 * sig + ci[1])
    out[e + 1] = lo
    out[e + 2] = hi
    if lo > hi:
        clear_row(2, out)
        out[e] = 1.0
        return INFEASIBLE
    g = min(max(0.0, lo), hi)
    out[e] = g
    xb = (0.5 * sig + g, 0.5 * sig - g)
    for i in range(2):
        for r in range(3):
            out[3 * i + r] = R[0, r] * xb[i] + R[1, r] * y[i] + R[2, r] * z[i]
    if not finish_row(U, p, c, lbar, phi, d, out):
        clear_row(2, out)
        return INACCURATE
    return OPTIMAL


@jit_parallel
def cf_many(
    W: np.ndarray,
    geo: np.ndarray,
    lim: np.ndarray,
    ell: float,
    outs: np.ndarray,
    status: np.ndarray,
) -> None:
    """:func:`cf_one` over the rows of W (m, 6) in parallel."""
    for i in prange(W.shape[0]):
        status[i] = cf_one(W[i], geo, lim, ell, outs[i])
