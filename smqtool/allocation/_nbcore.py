"""Shared compiled (numba) helpers of the allocators: small dense solves, feasibility margin, result figures.

Notation and units are those of :mod:`smqtool.allocation._kernels` (normalised
forces, ``Lambda = a + Z gamma``). Status codes and tuning constants of the
compiled solvers live here so that every kernel module can use them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

OPTIMAL, INFEASIBLE, BOUNDARY, FAILED = 0, 1, 2, 3

#: Newton iterations allowed per centring step and in total (both phases).
MAX_NEWTON_PER_CENTRING = 60
MAX_NEWTON_TOTAL = 400
#: Barrier parameter growth factor mu (Boyd & Vandenberghe, Section 11.3).
MU = 100.0
#: Centring stops when the squared Newton decrement is below this.
NEWTON_TOL = 1e-10
#: A last centring that stalls (round-off) is still accepted when its decrement is below this.
FINAL_NEWTON_TOL = 1e-6
#: The KKT polish is tried after each centring with s >= POLISH_S (normalised units).
POLISH_S = 1.0
#: Newton iterations allowed on a KKT system (polish and active-set guess).
KKT_MAX_NEWTON = 12
#: Phase II starts at this barrier parameter (normalised units; a gap bound of 3n/100).
S0 = 100.0


@njit(cache=True)
def chol_solve(H: np.ndarray, g: np.ndarray, k: int, x: np.ndarray, W: np.ndarray) -> bool:
    """Solve ``H x = g`` for symmetric positive definite H (k x k) by Cholesky; False if not PD."""
    for j in range(k):
        s = H[j, j]
        for m in range(j):
            s -= W[j, m] * W[j, m]
        if not s > 0.0:
            return False
        W[j, j] = np.sqrt(s)
        for i in range(j + 1, k):
            t = H[i, j]
            for m in range(j):
                t -= W[i, m] * W[j, m]
            W[i, j] = t / W[j, j]
    for i in range(k):
        t = g[i]
        for m in range(i):
            t -= W[i, m] * x[m]
        x[i] = t / W[i, i]
    for i in range(k - 1, -1, -1):
        t = x[i]
        for m in range(i + 1, k):
            t -= W[m, i] * x[m]
        x[i] = t / W[i, i]
    return True


@njit(cache=True)
def lu_solve(A: np.ndarray, b: np.ndarray, K: int, x: np.ndarray) -> bool:
    """Solve ``A x = b`` (K x K, general) by Gaussian elimination with partial pivoting; A, b are overwritten."""
    for col in range(K):
        piv = col
        best = abs(A[col, col])
        for r in range(col + 1, K):
            if abs(A[r, col]) > best:
                best = abs(A[r, col])
                piv = r
        if not best > 1e-300:
            return False
        if piv != col:
            for m in range(K):
                A[col, m], A[piv, m] = A[piv, m], A[col, m]
            b[col], b[piv] = b[piv], b[col]
        for r in range(col + 1, K):
            f = A[r, col] / A[col, col]
            if f != 0.0:
                for m in range(col, K):
                    A[r, m] -= f * A[col, m]
                b[r] -= f * b[col]
    for r in range(K - 1, -1, -1):
        t = b[r]
        for m in range(r + 1, K):
            t -= A[r, m] * x[m]
        x[r] = t / A[r, r]
    return True


@njit(cache=True)
def lam_from_gamma(a: np.ndarray, Z: np.ndarray, gam: np.ndarray, L: np.ndarray) -> None:
    """``L = a + Z gam`` (all (3n,), Z (3n, k))."""
    N, k = Z.shape
    for r in range(N):
        v = a[r]
        for j in range(k):
            v += Z[r, j] * gam[j]
        L[r] = v


@njit(cache=True)
def strict_margin(L: np.ndarray, p: np.ndarray, c: np.ndarray, lb: np.ndarray) -> float:
    """``max_i max(c_i |L_i| - p_i.L_i, |L_i| - lb_i)``: < 0 iff L is strictly inside every K_i."""
    n = p.shape[0]
    worst = -np.inf
    for i in range(n):
        x0, x1, x2 = L[3 * i], L[3 * i + 1], L[3 * i + 2]
        nx = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        v = max(c[i] * nx - pl, nx - lb[i])
        if not v == v:
            return np.inf  # NaN: not a feasible point
        if v > worst:
            worst = v
    return worst


@njit(cache=True)
def finish(
    U: np.ndarray,
    L: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    lbar: np.ndarray,
    phi: np.ndarray,
    d: np.ndarray,
    out: np.ndarray,
) -> float:
    """Thrust, tilt (atan2 form), their uses and the violations of an allocation L (3n,) [N].

    Writes ``out[:n] = |L_i|`` [N], ``out[n:2n] = tilt_i`` [rad], ``out[2n:3n] = |L_i|/lbar_i``,
    ``out[3n:4n] = tilt_i/phi_i`` and ``out[4n:4n+3] = [max |B L + U|,
    max (c_i|L_i| - p_i.L_i)+, max (|L_i| - lbar_i)+]``; returns the cost 1/2 |L|^2 [N^2].
    """
    n = p.shape[0]
    f0, f1, f2 = U[0], U[1], U[2]
    t0, t1, t2 = U[3], U[4], U[5]
    cone = 0.0
    thr = 0.0
    cost = 0.0
    for i in range(n):
        x0, x1, x2 = L[3 * i], L[3 * i + 1], L[3 * i + 2]
        nx2 = x0 * x0 + x1 * x1 + x2 * x2
        cost += 0.5 * nx2
        nx = np.sqrt(nx2)
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        q0 = p[i, 1] * x2 - p[i, 2] * x1
        q1 = p[i, 2] * x0 - p[i, 0] * x2
        q2 = p[i, 0] * x1 - p[i, 1] * x0
        out[i] = nx
        tl = np.arctan2(np.sqrt(q0 * q0 + q1 * q1 + q2 * q2), pl) if nx > 0.0 else 0.0
        out[n + i] = tl
        out[2 * n + i] = nx / lbar[i]
        out[3 * n + i] = tl / phi[i]
        cone = max(cone, c[i] * nx - pl)
        thr = max(thr, nx - lbar[i])
        # U + B L: forces sum L_i, moments sum d_i x L_i
        f0 += x0
        f1 += x1
        f2 += x2
        t0 += d[i, 1] * x2 - d[i, 2] * x1
        t1 += d[i, 2] * x0 - d[i, 0] * x2
        t2 += d[i, 0] * x1 - d[i, 1] * x0
    eq = max(abs(f0), abs(f1), abs(f2), abs(t0), abs(t1), abs(t2))
    out[4 * n] = eq
    out[4 * n + 1] = cone
    out[4 * n + 2] = thr
    return cost


@njit(cache=True)
def active_flags(fig: np.ndarray, n: int, flags: np.ndarray) -> int:
    """Active-limit flags of an allocation from the figures block of :func:`finish`.

    ``fig`` is the ``out`` block written by :func:`finish` (thrust, tilt, thrust
    use, tilt use, violations); ``flags`` (2n,) receives ``[thrust_i, joint_i]``
    as 1.0/0.0, a limit counting as active when its use exceeds 1 - 1e-6 (a joint
    limit only for a quadrotor with thrust > 1e-9 N). Returns the number of active limits.
    """
    na = 0
    for i in range(n):
        ft = 1.0 if fig[2 * n + i] > 1.0 - 1e-6 else 0.0
        fj = 1.0 if (fig[3 * n + i] > 1.0 - 1e-6 and fig[i] > 1e-9) else 0.0
        flags[2 * i] = ft
        flags[2 * i + 1] = fj
        na += int(ft + fj)
    return na
