"""Compiled (numba) entry points of the barrier allocator (Section IV-B): one wrench, a batch, a polish.

Everything here works on plain float arrays in *normalised* units (forces
divided by a scale ``sc`` = max lambda_bar_i, so numbers are O(1)); the
Python wrappers in :mod:`smqtool.allocation.barrier` convert units, check
inputs and build result objects. Notation (one sample):

``a`` (3n,)
    Lambda^dagger = -B^T (B B^T)^{-1} U, the minimum-norm solution of (10).
``Z`` (3n, k)
    Orthonormal basis of null(B), k = 3n - 6; ``Lambda = a + Z gamma`` (22).
``p`` (n, 3), ``c`` (n,), ``c2`` (n,), ``lb`` (n,)
    Joint axes, cos phi_i, cos^2 phi_i and lambda_bar_i / sc.

Phase II minimises ``s/2 |gamma|^2 - sum_i [log q_i + log r_i]`` with
``q_i = (p_i.L_i)^2 - cos^2 phi_i |L_i|^2 = -C_{1,i}`` restricted to the right
nappe ``p_i.L_i > 0`` (the SOC form (2) of the joint limit, NOTES.md Section 1)
and ``r_i = lambda_bar_i^2 - |L_i|^2 = -C_{2,i}`` (Eq. (26) with the NOTES.md
Section 4 erratum). Since ``Z^T a = 0`` and Z is orthonormal,
``1/2 |Lambda|^2 = 1/2 |a|^2 + 1/2 |gamma|^2``.

Status codes returned by the kernels: :data:`OPTIMAL`, :data:`INFEASIBLE`
(Phase I proved that no allocation exists), :data:`BOUNDARY` (Phase I could
not separate the wrench from the boundary of the feasible set: no strictly
feasible point was found and none was excluded), :data:`FAILED` (numerical
trouble). The last two are handed to the SOCP by the wrappers.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit, prange

from smqtool.allocation._barrier_kernel import barrier_solve
from smqtool.allocation._kkt import kkt_from_point
from smqtool.allocation._nbcore import (
    BOUNDARY,
    FAILED,
    INFEASIBLE,
    MU,
    NEWTON_TOL,
    OPTIMAL,
    S0,
    active_flags,
    finish,
)

__all__ = [
    "BOUNDARY",
    "FAILED",
    "INFEASIBLE",
    "OPTIMAL",
    "allocate_many",
    "allocate_one",
    "finish",
    "out_width",
    "polish_point",
]

# ---- packed single-call and batch entry points ------------------------------------------
# Static platform data are packed in ONE float array (fewer arguments = cheaper numba
# dispatch, which matters at a few microseconds per call). Layout, for n quadrotors
# and k = 3n - 6: Pd (3n*6, -B^T (B B^T)^-1 / sc), Z (3n*k), p (3n), c, c2, lb (n each,
# normalised), lbar (n, N), phi (n, rad), d (3n, m), sc (1), G = Z_i^T Z_i (n*k*k), Pz = Z_i^T p_i (n*k).


@njit(cache=True)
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
    return Pd, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz


def out_width(n: int) -> int:
    """Length of one output row of :func:`allocate_one` for n quadrotors."""
    k = 3 * n - 6
    return 3 * n + 2 * k + 4 * n + 3 + 5 + 1 + 2 * n + 1


@njit(cache=True)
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
    gam = out[N : N + k]
    gw = out[N + k : N + 2 * k]
    o = N + 2 * k
    info = out[o + 4 * n + 3 : o + 4 * n + 8]
    if polish:
        st = barrier_solve(a, Z, p, c, c2, lb, G, Pz, eps, delta, gam0, L, gam, gw, info)
    else:  # the paper's method alone: no active-set step, no KKT polish
        st = barrier_solve(
            a, Z, p, c, c2, lb, G, Pz, eps, delta, gam0, L, gam, gw, info, MU, S0, NEWTON_TOL, 10.0, True, np.inf, False
        )
    if st == OPTIMAL:
        for r in range(N):
            L[r] *= sc
        out[o + 4 * n + 8] = finish(U, L, p, c, lbar, phi, d, out[o : o + 4 * n + 3])
        out[o + 6 * n + 9] = active_flags(out[o : o + 4 * n + 3], n, out[o + 4 * n + 9 : o + 6 * n + 9])
    else:
        for r in range(o, o + 4 * n + 3):
            out[r] = 0.0
        for r in range(o + 4 * n + 9, o + 6 * n + 10):
            out[r] = 0.0
        for r in range(N):
            L[r] = 0.0
        out[o + 4 * n + 8] = np.inf
    return st


@njit(cache=True)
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
    """Barrier allocation of one wrench U (6,) [N, N m] with packed data D (see above).

    ``polish=False`` runs the paper's barrier method alone (no active-set step, no KKT
    polish). ``out`` (out_width(n),) receives ``L (3n) [N] | gamma (k) | warm gamma (k) |
    thrust (n) | tilt (n) | thrust use (n) | tilt use (n) | violations (3) | info (5) |
    cost (1) | active flags (2n: thrust_i, joint_i) | number of active limits (1)``;
    returns the status. A limit is active when its use exceeds 1 - 1e-6.
    """
    Pd, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz = _unpack(D, n)
    N = 3 * n
    a = np.empty(N)
    for r in range(N):
        v = 0.0
        for j in range(6):
            v += Pd[r, j] * U[j]
        a[r] = v
    return _solve_row(U, a, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz, eps, delta, gam0, out, polish)


@njit(cache=True, parallel=True)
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
    Pd, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz = _unpack(D, n)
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
        status[i] = _solve_row(W[i], A[i], Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz, eps, delta, g0, outs[i], polish)


@njit(cache=True)
def polish_point(U: np.ndarray, D: np.ndarray, n: int, L0: np.ndarray, out: np.ndarray) -> bool:
    """:func:`kkt_from_point` on an allocation L0 (3n,) [N] of U, writing an output row like :func:`allocate_one`."""
    Pd, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz = _unpack(D, n)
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
    if not kkt_from_point(a, Z, p, c, c2, lb, G, Pz, Ln, 1e-6, L, out[N : N + k]):
        return False
    for r in range(N + k, N + 2 * k):
        out[r] = 0.0  # no interior point: the next warm start is gamma = 0
    for r in range(N):
        L[r] *= sc
    o = N + 2 * k
    out[o + 4 * n + 8] = finish(U, L, p, c, lbar, phi, d, out[o : o + 4 * n + 3])
    for r in range(o + 4 * n + 3, o + 4 * n + 8):
        out[r] = 0.0
    out[o + 6 * n + 9] = active_flags(out[o : o + 4 * n + 3], n, out[o + 4 * n + 9 : o + 6 * n + 9])
    return True
