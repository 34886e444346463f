"""Compiled (numba) KKT solves of the allocation problem (23)-(25): active-set step, polish, verification.

A guessed active set (limits held as equalities) is solved by Newton's method
on the KKT system in ``(gamma, nu)``; the answer counts only after it verifies
as a KKT point of the convex problem (see :func:`kkt_newton`). Units and
notation as in :mod:`smqtool.allocation.kernels.barrier`.
"""

from __future__ import annotations

import numpy as np

from smqtool.allocation.kernels.core import KKT_MAX_NEWTON, jit_kernel, lam_from_gamma, lu_solve


@jit_kernel
def _kkt_residual(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
    G: np.ndarray,
    Pz: np.ndarray,
    gam: np.ndarray,
    nu: np.ndarray,
    act_q: np.ndarray,
    act_r: np.ndarray,
    L: np.ndarray,
    F: np.ndarray,
    J: np.ndarray,
    zx: np.ndarray,
) -> None:
    """Residual F and Jacobian J of the KKT system of (23)-(25) with the guessed active set.

    Unknowns ``(gamma, nu)``; active limits as equalities ``g = 0`` with
    ``g_cone = -q_i`` and ``g_ball = |L_i|^2 - lb_i^2``; stationarity
    ``gamma + sum_j nu_j Z_i^T grad g_j = 0`` (recall ``Z^T a = 0``). In gamma,
    ``Z_i^T grad g_cone = -2 (pl Pz_i - c2 Z_i^T x)``, ``Z_i^T Hess g_cone Z_i =
    -2 Pz_i Pz_i^T + 2 c2 G_i``, ``Z_i^T grad g_ball = 2 Z_i^T x`` and
    ``Z_i^T Hess g_ball Z_i = 2 G_i`` (``G_i = Z_i^T Z_i``, ``Pz_i = Z_i^T p_i``).
    zx: work array (k,).
    """
    n = p.shape[0]
    k = Z.shape[1]
    K = F.shape[0]
    lam_from_gamma(a, Z, gam, L)
    for r in range(K):
        F[r] = 0.0
        for m in range(K):
            J[r, m] = 0.0
    for j in range(k):
        F[j] = gam[j]
        J[j, j] = 1.0
    for i in range(n):
        if act_q[i] < 0 and act_r[i] < 0:
            continue
        r0 = 3 * i
        x0, x1, x2 = L[r0], L[r0 + 1], L[r0 + 2]
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        nx2 = x0 * x0 + x1 * x1 + x2 * x2
        for j in range(k):
            zx[j] = Z[r0, j] * x0 + Z[r0 + 1, j] * x1 + Z[r0 + 2, j] * x2
        jq = act_q[i]
        if jq >= 0:
            row = k + jq
            F[row] = -(pl * pl - c2[i] * nx2)
            w = nu[jq]
            for j in range(k):
                zg = -2.0 * (pl * Pz[i, j] - c2[i] * zx[j])
                F[j] += w * zg
                J[j, row] = zg
                J[row, j] = zg
                wp = -2.0 * w * Pz[i, j]
                for m in range(k):
                    J[j, m] += wp * Pz[i, m] + 2.0 * w * c2[i] * G[i, j, m]
        jr = act_r[i]
        if jr >= 0:
            row = k + jr
            F[row] = nx2 - lb[i] * lb[i]
            w = nu[jr]
            for j in range(k):
                zg = 2.0 * zx[j]
                F[j] += w * zg
                J[j, row] = zg
                J[row, j] = zg
                for m in range(k):
                    J[j, m] += 2.0 * w * G[i, j, m]


@jit_kernel
def kkt_polish(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
    G: np.ndarray,
    Pz: np.ndarray,
    gam: np.ndarray,
    s: float,
    Lout: np.ndarray,
    gout: np.ndarray,
) -> bool:
    """Finish a barrier solve exactly: Newton on the KKT system of the guessed active set, then verify.

    The active set is guessed from the barrier's dual estimates
    ``nu_j = 1 / (s (-g_j))``: a limit is active when ``nu_j > -g_j``. After
    Newton converges, the point is accepted only if it is a KKT point of the
    convex problem: every limit holds (active ones to round-off, on the right
    nappe), every multiplier is >= 0 and the stationarity residual is < 1e-12.
    (On the cone surface ``grad(-q) = 2 cos(phi)|L| grad(cos(phi)|L| - p.L)``, a
    positive multiple of the gradient of the convex SOC form, so nu >= 0 is the
    sign condition of the convex problem.) Points near an apex (|L_i| < 1e-3)
    are not polished. Returns False when the guess does not verify.
    """
    n = p.shape[0]
    k = Z.shape[1]
    N = 3 * n
    act_q = np.full(n, -1)
    act_r = np.full(n, -1)
    na = 0
    L = np.empty(N)
    lam_from_gamma(a, Z, gam, L)
    for i in range(n):
        x0, x1, x2 = L[3 * i], L[3 * i + 1], L[3 * i + 2]
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        nx2 = x0 * x0 + x1 * x1 + x2 * x2
        if nx2 < 1e-6:
            return False
        q = pl * pl - c2[i] * nx2
        r = lb[i] * lb[i] - nx2
        if 1.0 / (s * q) > q:
            act_q[i] = na
            na += 1
        if 1.0 / (s * r) > r:
            act_r[i] = na
            na += 1
    if na == 0 or na > k:
        return False
    x = np.empty(k + na)
    for j in range(k):
        x[j] = gam[j]
    for i in range(n):
        x0, x1, x2 = L[3 * i], L[3 * i + 1], L[3 * i + 2]
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        nx2 = x0 * x0 + x1 * x1 + x2 * x2
        if act_q[i] >= 0:
            x[k + act_q[i]] = 1.0 / (s * (pl * pl - c2[i] * nx2))
        if act_r[i] >= 0:
            x[k + act_r[i]] = 1.0 / (s * (lb[i] * lb[i] - nx2))
    return kkt_newton(a, Z, p, c, c2, lb, G, Pz, x, act_q, act_r, Lout, gout)


@jit_kernel
def kkt_from_violations(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
    G: np.ndarray,
    Pz: np.ndarray,
    Lout: np.ndarray,
    gout: np.ndarray,
) -> bool:
    """Try the active set "limits broken by the minimum-norm solution Lambda^dagger" directly.

    Newton on the KKT system from ``gamma = 0, nu = 0`` with that guess, then the
    same verification as :func:`kkt_polish`; False (and no output) when it fails,
    in which case the barrier method runs. Quadrotors near the apex are not guessed.
    """
    n = p.shape[0]
    k = Z.shape[1]
    act_q = np.full(n, -1)
    act_r = np.full(n, -1)
    na = 0
    for i in range(n):
        x0, x1, x2 = a[3 * i], a[3 * i + 1], a[3 * i + 2]
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        nx2 = x0 * x0 + x1 * x1 + x2 * x2
        if nx2 < 1e-6:
            return False
        if pl <= 0.0 or pl * pl - c2[i] * nx2 <= 0.0:
            act_q[i] = na
            na += 1
        if lb[i] * lb[i] - nx2 <= 0.0:
            act_r[i] = na
            na += 1
    if na == 0 or na > k:
        return False
    x = np.zeros(k + na)
    return kkt_newton(a, Z, p, c, c2, lb, G, Pz, x, act_q, act_r, Lout, gout)


@jit_kernel
def kkt_from_point(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
    G: np.ndarray,
    Pz: np.ndarray,
    L0: np.ndarray,
    tol: float,
    Lout: np.ndarray,
    gout: np.ndarray,
) -> bool:
    """Polish a near-optimal allocation L0 (3n,, normalised, e.g. an SOCP solution) to a verified KKT point.

    Limits within ``tol`` of being active at L0 form the active set; Newton starts
    at ``gamma = Z^T L0``, ``nu = 0``. Same verification as :func:`kkt_newton`.
    """
    n = p.shape[0]
    k = Z.shape[1]
    act_q = np.full(n, -1)
    act_r = np.full(n, -1)
    na = 0
    for i in range(n):
        x0, x1, x2 = L0[3 * i], L0[3 * i + 1], L0[3 * i + 2]
        nx = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        if nx < 1e-3:
            return False
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        if c[i] * nx - pl > -tol:
            act_q[i] = na
            na += 1
        if nx - lb[i] > -tol:
            act_r[i] = na
            na += 1
    if na > k:
        return False
    x = np.zeros(k + na)
    for j in range(k):
        v = 0.0
        for r in range(3 * n):
            v += Z[r, j] * L0[r]
        x[j] = v
    return kkt_newton(a, Z, p, c, c2, lb, G, Pz, x, act_q, act_r, Lout, gout)


@jit_kernel
def kkt_newton(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
    G: np.ndarray,
    Pz: np.ndarray,
    x: np.ndarray,
    act_q: np.ndarray,
    act_r: np.ndarray,
    Lout: np.ndarray,
    gout: np.ndarray,
) -> bool:
    """Newton on the KKT system of a guessed active set from ``x = (gamma, nu)``, then verify.

    Accepts only a KKT point of the convex problem: stationarity residual
    < 1e-12, every multiplier >= 0, every limit satisfied (active ones to
    1e-13, normalised) on the right nappe. Writes Lout (3n,), gout (k,) on success.
    """
    n = p.shape[0]
    k = Z.shape[1]
    N = 3 * n
    K = x.shape[0]
    na = K - k
    nu = x[k:]
    g_ = x[:k]
    L = np.empty(N)
    F = np.empty(K)
    J = np.empty((K, K))
    dx = np.empty(K)
    zx = np.empty(k)
    res = np.inf
    prev = np.inf
    for _ in range(KKT_MAX_NEWTON):
        _kkt_residual(a, Z, p, c2, lb, G, Pz, g_, nu, act_q, act_r, L, F, J, zx)
        res = 0.0
        for r in range(K):
            res = max(res, abs(F[r]))
        # converged, or stuck at round-off level (quadratic convergence has stopped)
        if res < 1e-14 or (res < 1e-12 and res > 0.25 * prev):
            break
        if res > 1e3 * prev:
            return False  # diverging: a wrong guess
        prev = res
        for r in range(K):
            F[r] = -F[r]
        if not lu_solve(J, F, K, dx):
            return False
        for r in range(K):
            x[r] += dx[r]
    if not res < 1e-12:
        return False
    for j in range(na):
        if nu[j] < 0.0:
            return False
    lam_from_gamma(a, Z, g_, L)
    for i in range(n):
        x0, x1, x2 = L[3 * i], L[3 * i + 1], L[3 * i + 2]
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        nx = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        if pl <= 0.0 or c[i] * nx - pl > 1e-13 or nx - lb[i] > 1e-13:
            return False
    for r in range(N):
        Lout[r] = L[r]
    for j in range(k):
        gout[j] = g_[j]
    return True
