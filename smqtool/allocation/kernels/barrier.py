"""Compiled (numba) entry points of the barrier allocator (Section IV-B): one wrench, a batch, a polish.

Everything here works on plain float arrays in *normalised* units (forces
divided by a scale ``sc`` = max lambda_bar_i, so numbers are O(1)); the
Python wrapper :mod:`smqtool.allocation.barrier` converts units, checks
inputs and builds result objects. Notation (one sample):

``a`` (3n,)
    Lambda^dagger = -B^T (B B^T)^{-1} U, the minimum-norm solution of (10).
``Z`` (3n, k)
    Orthonormal basis of null(B), k = 3n - 6; ``Lambda = a + Z gamma`` (22).
``p`` (n, 3), ``c`` (n,), ``c2`` (n,), ``lb`` (n,)
    Joint axes, cos phi_i, cos^2 phi_i and lambda_bar_i / sc.

Output row: the layout of :mod:`smqtool.allocation.kernels.layout`, with the
barrier's block ``gamma (k) | warm-start gamma (k) | info (5)`` (info as in
:func:`~smqtool.allocation.kernels.barrier_method.barrier_solve`).

Status codes (:mod:`smqtool.allocation.kernels.core`): OPTIMAL, INFEASIBLE
(Phase I proved that no allocation exists), TOO_LARGE (U beyond any possible
thrust), BOUNDARY (Phase I could not separate the wrench from the boundary of
the feasible set), FAILED (numerical trouble) and INACCURATE (an answer that
missed the tolerances of :func:`~smqtool.allocation.kernels.core.finish_row`).
The last three are handed to the SOCP by the wrapper.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import prange

from smqtool.allocation.kernels.barrier_kkt import kkt_from_point
from smqtool.allocation.kernels.barrier_method import barrier_solve
from smqtool.allocation.kernels.core import (
    INACCURATE,
    MU,
    NEWTON_TOL,
    OPTIMAL,
    S0,
    TOO_LARGE,
    beyond_thrust,
    clear_row,
    finish_row,
    jit_kernel,
    jit_parallel,
)
from smqtool.allocation.kernels.layout import BARRIER_INFO, barrier_extra, extra_at, width

__all__ = ["allocate_many", "allocate_one", "out_width", "polish_point"]

# Static platform data are packed in ONE float array (fewer arguments = cheaper numba
# dispatch, which matters at a few microseconds per call). Layout, for n quadrotors
# and k = 3n - 6: Pd (3n*6, -B^T (B B^T)^-1 / sc), Z (3n*k), p (3n), c, c2, lb (n each,
# normalised), lbar (n, N), phi (n, rad), d (3n, m), sc (1), G = Z_i^T Z_i (n*k*k), Pz = Z_i^T p_i (n*k),
# fmax = sum lbar_i (1, N), tmax = sum |d_i| lbar_i (1, N m).


@jit_kernel
def _unpack(D: np.ndarray, n: int) -> tuple[Any, ...]:
    N = 3 * n
    k = N - 6
    o = 0
    Pd = D[o : o + 6 * N].reshape(N, 6)
    o += 6 * N
    Z = D[o : o + N * k].reshape(N, k)
    o += N * k
    p = D[o : o + N].reshape(n, 3)
    o += N
    c = D[o : o + n]
    c2 = D[o + n : o + 2 * n]
    lb = D[o + 2 * n : o + 3 * n]
    lbar = D[o + 3 * n : o + 4 * n]
    phi = D[o + 4 * n : o + 5 * n]
    o += 5 * n
    d = D[o : o + N].reshape(n, 3)
    sc = D[o + N]
    o += N + 1
    G = D[o : o + n * k * k].reshape(n, k, k)
    o += n * k * k
    Pz = D[o : o + n * k].reshape(n, k)
    o += n * k
    return Pd, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz, D[o], D[o + 1]


def out_width(n: int) -> int:
    """Length of one output row of :func:`allocate_one` for n quadrotors."""
    return int(width.py_func(n, barrier_extra.py_func(n)))


@jit_kernel
def _solve_row(
    U: np.ndarray,
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
    lbar: np.ndarray,
    phi: np.ndarray,
    d: np.ndarray,
    sc: float,
    G: np.ndarray,
    Pz: np.ndarray,
    fmax: float,
    tmax: float,
    eps: float,
    delta: float,
    gam0: np.ndarray,
    out: np.ndarray,
    polish: bool,
) -> int:
    """Solve one wrench U given ``a = Lambda^dagger / sc``; fills the output row (see :func:`allocate_one`)."""
    n = p.shape[0]
    N = 3 * n
    k = N - 6
    L = out[:N]
    e = extra_at(n)
    gam = out[e : e + k]
    gw = out[e + k : e + 2 * k]
    info = out[e + 2 * k : e + 2 * k + BARRIER_INFO]
    if beyond_thrust(U, fmax, tmax):
        for r in range(BARRIER_INFO):
            info[r] = 0.0
        st = TOO_LARGE
    elif polish:
        st = barrier_solve(a, Z, p, c, c2, lb, G, Pz, eps, delta, gam0, L, gam, gw, info)
    else:  # the paper's method alone: no active-set step, no KKT polish
        st = barrier_solve(
            a, Z, p, c, c2, lb, G, Pz, eps, delta, gam0, L, gam, gw, info, MU, S0, NEWTON_TOL, 10.0, True, np.inf, False
        )
    if st == OPTIMAL:
        for r in range(N):
            L[r] *= sc
        if not finish_row(U, p, c, lbar, phi, d, out):
            st = INACCURATE  # (10), a cone or a bound missed in physical units: hand over
    if st != OPTIMAL:
        clear_row(n, out)
    return st


@jit_kernel
def allocate_one(
    U: np.ndarray,
    D: np.ndarray,
    n: int,
    eps: float,
    delta: float,
    gam0: np.ndarray,
    out: np.ndarray,
    polish: bool = True,
) -> int:
    """Barrier allocation of one wrench U (6,) [N, N m] with packed data D (see above); returns the status.

    ``polish=False`` runs the paper's barrier method alone (no active-set step, no KKT
    polish). ``out`` (out_width(n),) receives the row (module docstring).
    """
    Pd, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz, fmax, tmax = _unpack(D, n)
    N = 3 * n
    a = np.empty(N)
    for r in range(N):
        v = 0.0
        for j in range(6):
            v += Pd[r, j] * U[j]
        a[r] = v
    return _solve_row(U, a, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz, fmax, tmax, eps, delta, gam0, out, polish)


@jit_parallel
def allocate_many(
    W: np.ndarray,
    D: np.ndarray,
    n: int,
    eps: float,
    delta: float,
    outs: np.ndarray,
    status: np.ndarray,
    polish: bool = True,
) -> None:
    """:func:`allocate_one` over the rows of W (m, 6) in parallel (cold starts)."""
    Pd, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz, fmax, tmax = _unpack(D, n)
    m = W.shape[0]
    N = 3 * n
    g0 = np.zeros(N - 6)  # read only
    A = np.empty((m, N))
    for i in prange(m):
        for r in range(N):
            v = 0.0
            for j in range(6):
                v += Pd[r, j] * W[i, j]
            A[i, r] = v
        status[i] = _solve_row(
            W[i], A[i], Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz, fmax, tmax, eps, delta, g0, outs[i], polish
        )


@jit_kernel
def polish_point(U: np.ndarray, D: np.ndarray, n: int, L0: np.ndarray, out: np.ndarray) -> bool:
    """:func:`kkt_from_point` on an allocation L0 (3n,) [N] of U, writing a row like :func:`allocate_one`.

    False (row cleared) when the KKT point does not verify or misses the tolerances of ``finish_row``.
    """
    Pd, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz, fmax, tmax = _unpack(D, n)
    N = 3 * n
    k = N - 6
    a = np.empty(N)
    Ln = np.empty(N)
    for r in range(N):
        v = 0.0
        for j in range(6):
            v += Pd[r, j] * U[j]
        a[r] = v
        Ln[r] = L0[r] / sc
    L = out[:N]
    e = extra_at(n)
    if not kkt_from_point(a, Z, p, c, c2, lb, G, Pz, Ln, 1e-6, L, out[e : e + k]):
        clear_row(n, out)
        return False
    for r in range(e + k, e + 2 * k + BARRIER_INFO):
        out[r] = 0.0  # no interior point: the next warm start is gamma = 0; no barrier info
    for r in range(N):
        L[r] *= sc
    if not finish_row(U, p, c, lbar, phi, d, out):
        clear_row(n, out)
        return False
    return True
