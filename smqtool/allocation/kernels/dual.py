"""Compiled (numba) entry points of the dual allocator: one wrench, a batch (method in :mod:`.dual_newton`).

Output row: the layout of :mod:`smqtool.allocation.kernels.layout`, with the
dual's block ``z (6) | info (3: iterations, residual |grad g|_inf, certificate margin)``:
z is the last dual iterate (normalised transformed units) and the margin the
infeasibility certificate of :func:`dual_one`.

Status codes (:mod:`smqtool.allocation.kernels.core`): OPTIMAL, INFEASIBLE (with
a certificate), TOO_LARGE (U so large that the transformed wrench overflows;
beyond any possible thrust), BOUNDARY (neither converged nor certified),
FAILED (singular Newton system) and INACCURATE (an answer that missed the
tolerances of :func:`~smqtool.allocation.kernels.core.finish_row`). The last
three are handed to the SOCP by the wrapper.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import prange

from smqtool.allocation.kernels.core import (
    INACCURATE,
    INFEASIBLE,
    OPTIMAL,
    TOO_LARGE,
    beyond_thrust,
    clear_row,
    finish_row,
    jit_kernel,
    jit_parallel,
)
from smqtool.allocation.kernels.dual_newton import dual_solve, norm6, start_check
from smqtool.allocation.kernels.layout import DUAL_INFO, extra_at, width

__all__ = ["dual_many", "dual_one", "dual_out_width", "dual_rows"]

# Static data in ONE float array: Bt (6*3n), T/sc (36), p (3n), cos phi, sin phi, lb (n each,
# normalised), lbar (n, N), phi (n, rad), d (3n, m), sc (1), Hi = Bt_i Bt_i^T (36n),
# Nm (36: rows = orthonormal basis of null(B^T), zero rows beyond 6 - r), off_tol (1) [N, N m],
# lbn = sqrt(sum lb_i^2) (1, normalised), fmax = sum lbar_i (1, N), tmax = sum |d_i| lbar_i (1, N m).


@jit_kernel
def _unpack(D: np.ndarray, n: int) -> tuple[Any, ...]:
    """Views of the packed static data D (layout above) for n quadrotors."""
    N = 3 * n
    o = 0
    Bt = D[o : o + 6 * N].reshape(6, N)
    o += 6 * N
    Ts = D[o : o + 36].reshape(6, 6)
    o += 36
    p = D[o : o + N].reshape(n, 3)
    o += N
    c = D[o : o + n]
    sn = D[o + n : o + 2 * n]
    lb = D[o + 2 * n : o + 3 * n]
    lbar = D[o + 3 * n : o + 4 * n]
    phi = D[o + 4 * n : o + 5 * n]
    o += 5 * n
    d = D[o : o + N].reshape(n, 3)
    sc = D[o + N]
    o += N + 1
    Hi = D[o : o + 36 * n].reshape(n, 6, 6)
    o += 36 * n
    Nm = D[o : o + 36].reshape(6, 6)
    off_tol = D[o + 36]
    lbn = D[o + 37]
    return Bt, Ts, p, c, sn, lb, lbar, phi, d, sc, Hi, Nm, off_tol, lbn, D[o + 38], D[o + 39]


def dual_out_width(n: int) -> int:
    """Length of one output row of :func:`dual_one` for n quadrotors (module docstring)."""
    return int(width.py_func(n, 6 + DUAL_INFO))


@jit_kernel
def _solve_row(
    U: np.ndarray,
    Bt: np.ndarray,
    Ts: np.ndarray,
    Hi: np.ndarray,
    Nm: np.ndarray,
    off_tol: float,
    lbn: float,
    fmax: float,
    tmax: float,
    p: np.ndarray,
    c: np.ndarray,
    sn: np.ndarray,
    lb: np.ndarray,
    lbar: np.ndarray,
    phi: np.ndarray,
    d: np.ndarray,
    sc: float,
    tol: float,
    cert_tol: float,
    warm: bool,
    out: np.ndarray,
) -> int:
    """One wrench U (6,) [N, N m]: checks, minimum-norm shortcut, Newton; fills ``out`` (see :func:`dual_one`).

    About 100 lines long: the certificate branches share the transformed wrench Ut and the views
    of the row; as separate kernels they would need most of the 20 arguments each.
    """
    n = p.shape[0]
    N = 3 * n
    e = extra_at(n)
    tmp = np.empty(12)  # one allocation per call
    Ut = tmp[:6]
    info = out[e + 6 : e + 6 + DUAL_INFO]
    for a in range(6):
        v = 0.0
        for b in range(6):
            v += Ts[a, b] * U[b]
        Ut[a] = v
    L = out[:N]
    z = out[e : e + 6]
    nw = tmp[6:12]  # N^T U: the part of U no allocation can produce (rank < 6)
    for a in range(6):
        v = 0.0
        for b in range(6):
            v += Nm[a, b] * U[b]
        nw[a] = v
    off = norm6(nw)
    nu = norm6(Ut)
    info[0] = 0.0
    info[1] = 0.0
    if off > off_tol:  # certificate: w = N N^T U / off has h(w) = 0 < w.U = off
        for a in range(6):
            z[a] = 0.0
        info[2] = off
        st = INFEASIBLE
    elif nu > 2.0 * lbn:
        # |Ut| <= |L| <= sqrt(sum lb_i^2) = lbn for every feasible U (Bt has orthonormal rows), so
        # z = Ut separates (margin >= nu - lbn > 0). The margin nu - sum_i lb_i |P_C(L_i)| / nu is
        # evaluated on L / nu (the cone projection is positively homogeneous): no square can overflow
        for a in range(6):
            z[a] = Ut[a]
        for col in range(N):
            v = 0.0
            for a in range(6):
                v -= Bt[a, col] * (Ut[a] / nu)
            L[col] = v
        _, sup1 = start_check(L, p, c, sn, lb)
        info[2] = nu - sup1
        st = INFEASIBLE
    elif not nu < np.inf and beyond_thrust(U, fmax, tmax):  # Ut overflowed (|U| near 1e308): NaN or inf
        for a in range(6):
            z[a] = 0.0
        info[2] = 0.0
        st = TOO_LARGE
    elif warm:
        st = dual_solve(Ut, Bt, Hi, p, c, sn, lb, tol, cert_tol, z, L, info)
    else:
        # start at the minimum-norm solution L = -Bt^T Ut (z = Ut); when it lies in every K_i
        # it is optimal (P_K(L) = L, so grad g = Ut - Bt Bt^T Ut = 0) and no Newton step is needed
        for a in range(6):
            z[a] = Ut[a]
        for col in range(N):
            v = 0.0
            for a in range(6):
                v -= Bt[a, col] * Ut[a]
            L[col] = v
        inside, sup = start_check(L, p, c, sn, lb)
        info[2] = nu - sup / nu if nu > 0.0 else 0.0
        if inside:
            st = OPTIMAL
        elif info[2] > cert_tol:  # z = Ut already separates U from the feasible set
            st = INFEASIBLE
        else:
            st = dual_solve(Ut, Bt, Hi, p, c, sn, lb, tol, cert_tol, z, L, info)
    if st == OPTIMAL:
        for a in range(N):
            L[a] *= sc
        if not finish_row(U, p, c, lbar, phi, d, out):
            # checked in physical units: the recombination T amplifies round-off on
            # ill-conditioned designs (sigma_min / sigma_max ~ 1e-9); let the SOCP decide
            st = INACCURATE
    if st != OPTIMAL:
        clear_row(n, out)
    return st


@jit_kernel
def dual_one(U: np.ndarray, D: np.ndarray, n: int, tol: float, cert_tol: float, warm: bool, out: np.ndarray) -> int:
    """Dual allocation of one wrench U (6,) [N, N m] with packed data D; returns the status.

    ``out`` (dual_out_width(n),) receives the row (module docstring). The certificate is the
    margin ``(z.Ut - sum_i lb_i |P_C(v_i)|) / |z|`` (normalised), or,
    when z = 0, ``|N^T U|`` [N, N m] of a wrench with a component along null(B^T).
    With ``warm`` the solve starts from the z already in the row's z block, else from the
    minimum-norm solution.
    """
    Bt, Ts, p, c, sn, lb, lbar, phi, d, sc, Hi, Nm, off_tol, lbn, fmax, tmax = _unpack(D, n)
    return _solve_row(
        U, Bt, Ts, Hi, Nm, off_tol, lbn, fmax, tmax, p, c, sn, lb, lbar, phi, d, sc, tol, cert_tol, warm, out
    )


@jit_parallel
def dual_many(
    W: np.ndarray,
    D: np.ndarray,
    n: int,
    tol: float,
    cert_tol: float,
    warm: bool,
    outs: np.ndarray,
    status: np.ndarray,
) -> None:
    """:func:`dual_one` over the rows of W (m, 6) in parallel.

    ``warm`` is a run-time flag (the batch API passes False: cold starts) rather than a
    constant in this body: a literal ``False`` would make numba compile :func:`_solve_row`
    a second time (for ``Literal[bool]`` instead of ``bool``), about 15 s on a first run.
    """
    Bt, Ts, p, c, sn, lb, lbar, phi, d, sc, Hi, Nm, off_tol, lbn, fmax, tmax = _unpack(D, n)
    for i in prange(W.shape[0]):
        Ui, oi = W[i], outs[i]
        status[i] = _solve_row(
            Ui, Bt, Ts, Hi, Nm, off_tol, lbn, fmax, tmax, p, c, sn, lb, lbar, phi, d, sc, tol, cert_tol, warm, oi
        )


@jit_kernel
def dual_rows(
    W: np.ndarray,
    D: np.ndarray,
    n: int,
    tol: float,
    cert_tol: float,
    warm: bool,
    outs: np.ndarray,
    status: np.ndarray,
) -> None:
    """:func:`dual_many` on one thread: same rows, same results (batches below ``core.PARALLEL_MIN``)."""
    Bt, Ts, p, c, sn, lb, lbar, phi, d, sc, Hi, Nm, off_tol, lbn, fmax, tmax = _unpack(D, n)
    for i in range(W.shape[0]):
        status[i] = _solve_row(
            W[i], Bt, Ts, Hi, Nm, off_tol, lbn, fmax, tmax, p, c, sn, lb, lbar, phi, d, sc, tol, cert_tol, warm, outs[i]
        )
