"""Compiled (numba) kernels of the reduced barrier allocator (Section IV-B) and shared helpers.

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

import numpy as np
from numba import njit, prange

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
        if v > worst:
            worst = v
    return worst


@njit(cache=True)
def _phase2_value(L: np.ndarray, gam: np.ndarray, s: float, p: np.ndarray, c2: np.ndarray, lb: np.ndarray) -> float:
    """Phase II objective ``s/2 |gam|^2 - sum(log q_i + log r_i)``; +inf outside the domain."""
    n = p.shape[0]
    val = 0.0
    for j in range(gam.shape[0]):
        val += gam[j] * gam[j]
    val *= 0.5 * s
    for i in range(n):
        x0, x1, x2 = L[3 * i], L[3 * i + 1], L[3 * i + 2]
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        nx2 = x0 * x0 + x1 * x1 + x2 * x2
        q = pl * pl - c2[i] * nx2
        r = lb[i] * lb[i] - nx2
        if pl <= 0.0 or q <= 0.0 or r <= 0.0:
            return np.inf
        val -= np.log(q) + np.log(r)
    return val


@njit(cache=True)
def _phase2_derivs(
    L: np.ndarray,
    gam: np.ndarray,
    s: float,
    Z: np.ndarray,
    p: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
    G: np.ndarray,
    Pz: np.ndarray,
    g: np.ndarray,
    H: np.ndarray,
    zx: np.ndarray,
    zg: np.ndarray,
) -> None:
    """Gradient g (k,) and Hessian H (k, k) of the Phase II objective in gamma.

    Per quadrotor the Hessian in Lambda_i is ``alpha p p^T + beta I + q^-2 gq gq^T + 4 r^-2 x x^T``
    (``gq = grad q = 2 (pl p - c2 x)``, ``alpha = -2/q``, ``beta = 2 c2/q + 2/r``), so in gamma it is
    a sum of rank-one terms in ``Z_i^T p``, ``Z_i^T x`` plus ``beta Z_i^T Z_i``; ``G[i] = Z_i^T Z_i``
    and ``Pz[i] = Z_i^T p_i`` are precomputed. zx, zg: work arrays (k,).
    """
    n = p.shape[0]
    k = gam.shape[0]
    for j in range(k):
        g[j] = s * gam[j]
        for m in range(j, k):
            H[j, m] = 0.0
        H[j, j] = s
    for i in range(n):
        r0 = 3 * i
        x0, x1, x2 = L[r0], L[r0 + 1], L[r0 + 2]
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        nx2 = x0 * x0 + x1 * x1 + x2 * x2
        q = pl * pl - c2[i] * nx2
        r = lb[i] * lb[i] - nx2
        iq = 1.0 / q
        ir = 1.0 / r
        alpha = -2.0 * iq
        beta = 2.0 * c2[i] * iq + 2.0 * ir
        gam1 = iq * iq
        delt = 4.0 * ir * ir
        for j in range(k):
            zx[j] = Z[r0, j] * x0 + Z[r0 + 1, j] * x1 + Z[r0 + 2, j] * x2
            zg[j] = 2.0 * (pl * Pz[i, j] - c2[i] * zx[j])
            # Z_i^T grad, grad = -gq/q + 2 x/r
            g[j] += -zg[j] * iq + 2.0 * zx[j] * ir
        for j in range(k):
            aj = alpha * Pz[i, j]
            gj = gam1 * zg[j]
            dj = delt * zx[j]
            for m in range(j, k):
                H[j, m] += aj * Pz[i, m] + beta * G[i, j, m] + gj * zg[m] + dj * zx[m]
    for j in range(k):
        for m in range(j + 1, k):
            H[m, j] = H[j, m]


@njit(cache=True)
def _phase1_terms(
    L: np.ndarray, t: float, p: np.ndarray, c: np.ndarray, lb: np.ndarray, delta: float, fvals: np.ndarray
) -> float:
    """Smoothed Phase I constraint values f (2n,) and their max.

    ``f_cone_i = c_i nu_i - p_i.L_i`` and ``f_ball_i = nu_i - lb_i`` with the
    smoothed norm ``nu_i = sqrt(|L_i|^2 + delta^2) >= |L_i|`` (so each smoothed
    f is an upper bound of the true one, by at most ``delta``).
    """
    n = p.shape[0]
    worst = -np.inf
    for i in range(n):
        x0, x1, x2 = L[3 * i], L[3 * i + 1], L[3 * i + 2]
        nu = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2 + delta * delta)
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        fvals[2 * i] = c[i] * nu - pl
        fvals[2 * i + 1] = nu - lb[i]
        worst = max(worst, fvals[2 * i], fvals[2 * i + 1])
    return worst


@njit(cache=True)
def _phase1_value(fvals: np.ndarray, t: float, s: float) -> float:
    val = s * t
    for j in range(fvals.shape[0]):
        sl = t - fvals[j]
        if sl <= 0.0:
            return np.inf
        val -= np.log(sl)
    return val


@njit(cache=True)
def _phase1_derivs(
    L: np.ndarray,
    t: float,
    s: float,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    fvals: np.ndarray,
    delta: float,
    G: np.ndarray,
    Pz: np.ndarray,
    g: np.ndarray,
    H: np.ndarray,
    zx: np.ndarray,
    zc: np.ndarray,
    zb: np.ndarray,
) -> None:
    """Gradient (k+1,) and Hessian of ``s t - sum log(t - f_j)`` in y = (gamma, t).

    With ``grad f = w x/nu - e p`` (w = cos phi_i, e = 1 for the cone; w = 1, e = 0
    for the ball) and ``Hess f = (w/nu)(I - x x^T/nu^2)``, each term adds
    ``zf zf^T/sl^2 + (w/(nu sl)) (G_i - zx zx^T/nu^2)`` to the gamma block
    (``zf = Z_i^T grad f``, ``sl = t - f``). zx, zc, zb: work arrays (k,).
    """
    n = p.shape[0]
    k = Z.shape[1]
    K = k + 1
    for j in range(K):
        g[j] = 0.0
        for m in range(j, K):
            H[j, m] = 0.0
    g[k] = s
    for i in range(n):
        r0 = 3 * i
        x0, x1, x2 = L[r0], L[r0 + 1], L[r0 + 2]
        nu = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2 + delta * delta)
        inu = 1.0 / nu
        islc = 1.0 / (t - fvals[2 * i])
        islb = 1.0 / (t - fvals[2 * i + 1])
        beta = (c[i] * islc + islb) * inu
        betx = beta * inu * inu
        for j in range(k):
            zx[j] = Z[r0, j] * x0 + Z[r0 + 1, j] * x1 + Z[r0 + 2, j] * x2
            zc[j] = c[i] * zx[j] * inu - Pz[i, j]
            zb[j] = zx[j] * inu
            g[j] += zc[j] * islc + zb[j] * islb
            H[j, k] -= zc[j] * islc * islc + zb[j] * islb * islb
        g[k] -= islc + islb
        H[k, k] += islc * islc + islb * islb
        c2l = islc * islc
        b2l = islb * islb
        for j in range(k):
            cj = c2l * zc[j]
            bj = b2l * zb[j]
            xj = betx * zx[j]
            for m in range(j, k):
                H[j, m] += cj * zc[m] + bj * zb[m] + beta * G[i, j, m] - xj * zx[m]
    for j in range(K):
        for m in range(j + 1, K):
            H[m, j] = H[j, m]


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
def _kkt_residual(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
    gam: np.ndarray,
    nu: np.ndarray,
    act_q: np.ndarray,
    act_r: np.ndarray,
    L: np.ndarray,
    F: np.ndarray,
    J: np.ndarray,
) -> None:
    """Residual F and Jacobian J of the KKT system of (23)-(25) with the guessed active set.

    Unknowns ``(gamma, nu)``; active limits as equalities ``g = 0`` with
    ``g_cone = -q_i`` and ``g_ball = |L_i|^2 - lb_i^2``; stationarity
    ``gamma + sum_j nu_j Z_i^T grad g_j = 0`` (recall ``Z^T a = 0``).
    """
    n = p.shape[0]
    k = Z.shape[1]
    na = nu.shape[0]
    K = k + na
    lam_from_gamma(a, Z, gam, L)
    for r in range(K):
        F[r] = 0.0
        for m in range(K):
            J[r, m] = 0.0
    for j in range(k):
        F[j] = gam[j]
        J[j, j] = 1.0
    gx = np.empty(3)
    hx = np.empty((3, 3))
    for i in range(n):
        for which in range(2):
            jn = act_q[i] if which == 0 else act_r[i]
            if jn < 0:
                continue
            x0, x1, x2 = L[3 * i], L[3 * i + 1], L[3 * i + 2]
            x = (x0, x1, x2)
            pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
            nx2 = x0 * x0 + x1 * x1 + x2 * x2
            if which == 0:
                g = -(pl * pl - c2[i] * nx2)
                for u in range(3):
                    gx[u] = -2.0 * (pl * p[i, u] - c2[i] * x[u])
                    for v in range(3):
                        hx[u, v] = -2.0 * p[i, u] * p[i, v] + (2.0 * c2[i] if u == v else 0.0)
            else:
                g = nx2 - lb[i] * lb[i]
                for u in range(3):
                    gx[u] = 2.0 * x[u]
                    for v in range(3):
                        hx[u, v] = 2.0 if u == v else 0.0
            row = k + jn
            F[row] = g
            r0 = 3 * i
            for j in range(k):
                zg = Z[r0, j] * gx[0] + Z[r0 + 1, j] * gx[1] + Z[r0 + 2, j] * gx[2]
                F[j] += nu[jn] * zg
                J[j, row] = zg
                J[row, j] = zg
            for j in range(k):
                for m in range(k):
                    h = 0.0
                    for u in range(3):
                        zu = Z[r0 + u, j]
                        if zu != 0.0:
                            h += zu * (hx[u, 0] * Z[r0, m] + hx[u, 1] * Z[r0 + 1, m] + hx[u, 2] * Z[r0 + 2, m])
                    J[j, m] += nu[jn] * h


@njit(cache=True)
def kkt_polish(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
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
    return kkt_newton(a, Z, p, c, c2, lb, x, act_q, act_r, Lout, gout)


@njit(cache=True)
def kkt_from_violations(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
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
    return kkt_newton(a, Z, p, c, c2, lb, x, act_q, act_r, Lout, gout)


@njit(cache=True)
def kkt_from_point(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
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
    return kkt_newton(a, Z, p, c, c2, lb, x, act_q, act_r, Lout, gout)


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
    if not kkt_from_point(a, Z, p, c, c2, lb, Ln, 1e-6, L, out[N : N + k]):
        return False
    for r in range(N):
        L[r] *= sc
    o = N + 2 * k
    out[o + 4 * n + 8] = finish(U, L, p, c, lbar, phi, d, out[o : o + 4 * n + 3])
    for r in range(o + 4 * n + 3, o + 4 * n + 8):
        out[r] = 0.0
    na = 0
    for i in range(n):
        ft = 1.0 if out[o + 2 * n + i] > 1.0 - 1e-6 else 0.0
        fj = 1.0 if (out[o + 3 * n + i] > 1.0 - 1e-6 and out[o + i] > 1e-9) else 0.0
        out[o + 4 * n + 9 + 2 * i] = ft
        out[o + 4 * n + 10 + 2 * i] = fj
        na += int(ft + fj)
    out[o + 6 * n + 9] = na
    return True


@njit(cache=True)
def kkt_newton(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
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
    res = np.inf
    for _ in range(KKT_MAX_NEWTON):
        _kkt_residual(a, Z, p, c2, lb, g_, nu, act_q, act_r, L, F, J)
        res = 0.0
        for r in range(K):
            res = max(res, abs(F[r]))
        if res < 1e-14:
            break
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


@njit(cache=True)
def barrier_solve(
    a: np.ndarray,
    Z: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    c2: np.ndarray,
    lb: np.ndarray,
    G: np.ndarray,
    Pz: np.ndarray,
    eps: float,
    delta: float,
    gam0: np.ndarray,
    L: np.ndarray,
    gam: np.ndarray,
    gam_warm: np.ndarray,
    info: np.ndarray,
    mu: float = MU,
    s0: float = S0,
    ntol: float = NEWTON_TOL,
    s1: float = 10.0,
    predict: bool = True,
    polish_s: float = POLISH_S,
    try_guess: bool = True,
) -> int:
    """Reduced barrier method for one wrench (normalised units).

    Parameters
    ----------
    a : (3n,) Lambda^dagger. Z : (3n, k). p, c, c2, lb : see module docstring.
    G, Pz : (n, k, k), (n, k)
        ``Z_i^T Z_i`` and ``Z_i^T p_i`` (precomputed, see :func:`_phase2_derivs`).
    eps : float
        Target duality gap of the barrier method: stop when 3n/s < eps.
    delta : float
        Norm smoothing of Phase I (see :func:`_phase1_terms`).
    gam0 : (k,)
        Starting point (warm start; zeros for a cold start).
    L, gam : outputs (3n,), (k,)
        The allocation (normalised) and its gamma.
    gam_warm : output (k,)
        A deep-interior point (the first Phase II centre) to warm-start the next call with.
    info : output (5,)
        ``[Newton iterations, Phase I lower bound on min_gamma max_j f_j (NaN if not
        computed), final s, Newton iterations of Phase I, how it ended: 0 barrier gap or
        unconstrained, 1 KKT polish after a centring, 2 active-set guess (no barrier)]``.

    Returns
    -------
    int
        Status code (OPTIMAL, INFEASIBLE, BOUNDARY, FAILED).
    """
    n = p.shape[0]
    k = Z.shape[1]
    info[0] = 0.0
    info[1] = np.nan
    info[2] = 0.0
    info[3] = 0.0
    info[4] = 0.0
    for j in range(k):
        gam[j] = 0.0
    # 0. The unconstrained optimum gamma = 0 is optimal when it is strictly feasible.
    lam_from_gamma(a, Z, gam, L)
    if strict_margin(L, p, c, lb) < 0.0:
        for j in range(k):
            gam_warm[j] = 0.0
        return OPTIMAL
    # 0b. Active-set shortcut: the limits that Lambda^dagger breaks, solved as equalities
    # and verified as a KKT point (exact optimum) - otherwise the barrier method runs.
    if try_guess and kkt_from_violations(a, Z, p, c, c2, lb, L, gam):
        info[4] = 2.0
        return OPTIMAL
    # 1. Starting point: the warm start if it is strictly feasible, else Phase I from gamma = 0
    # (a warm start from another wrench is no better a Phase I start than the minimum-norm point).
    for j in range(k):
        gam[j] = gam0[j]
    lam_from_gamma(a, Z, gam, L)
    if not strict_margin(L, p, c, lb) < 0.0:
        for j in range(k):
            gam[j] = 0.0
        lam_from_gamma(a, Z, gam, L)
    iters = 0
    K = k + 1
    g = np.empty(K)
    H = np.empty((K, K))
    W = np.empty((K, K))
    dx = np.empty(K)
    gtry = np.empty(k)
    Ltry = np.empty(L.shape[0])
    fvals = np.empty(2 * n)
    ftry = np.empty(2 * n)
    zx = np.empty(k)
    zg = np.empty(k)
    zc = np.empty(k)
    zb = np.empty(k)
    if not strict_margin(L, p, c, lb) < 0.0:
        # Phase I: min t s.t. f_j(gamma) <= t (Boyd & Vandenberghe, Section 11.4.1).
        m1 = 2.0 * n
        t = _phase1_terms(L, 0.0, p, c, lb, delta, fvals) + 1.0
        s = s1
        found = False
        while True:
            centred1 = False
            for _ in range(MAX_NEWTON_PER_CENTRING):
                _phase1_derivs(L, t, s, Z, p, c, fvals, delta, G, Pz, g, H, zx, zc, zb)
                for j in range(K):
                    g[j] = -g[j]
                if not chol_solve(H, g, K, dx, W):
                    info[0] = iters
                    return FAILED
                lam2 = 0.0  # Newton decrement squared, grad^T H^-1 grad (g holds -grad)
                for j in range(K):
                    lam2 += g[j] * dx[j]
                if lam2 <= 1e-12:
                    centred1 = True
                    break
                f0 = _phase1_value(fvals, t, s)
                alpha = 1.0
                accepted = False
                while alpha > 1e-12:
                    for j in range(k):
                        gtry[j] = gam[j] + alpha * dx[j]
                    ttry: float = t + alpha * float(dx[k])
                    lam_from_gamma(a, Z, gtry, Ltry)
                    _phase1_terms(Ltry, ttry, p, c, lb, delta, ftry)
                    ft = _phase1_value(ftry, ttry, s)
                    if ft <= f0 - 0.25 * alpha * lam2:
                        accepted = True
                        break
                    alpha *= 0.5
                iters += 1
                if not accepted:
                    break
                for j in range(k):
                    gam[j] = gtry[j]
                t = ttry
                for j in range(2 * n):
                    fvals[j] = ftry[j]
                for j in range(L.shape[0]):
                    L[j] = Ltry[j]
                if strict_margin(L, p, c, lb) < 0.0:
                    found = True
                    break
                if iters >= MAX_NEWTON_TOTAL:
                    break
            if found:
                break
            if not centred1:
                # The duality bound t - m/s only holds on the central path: an
                # unfinished centring certifies nothing (hand over to the SOCP).
                info[0] = iters
                return BOUNDARY
            lower = t - m1 / s
            info[1] = lower
            if lower > 2.0 * delta + 1e-12:
                info[0] = iters
                return INFEASIBLE
            if m1 / s < 1e-13 or iters >= MAX_NEWTON_TOTAL:
                info[0] = iters
                return BOUNDARY
            s *= mu
    info[3] = iters
    # 2. Phase II: centring for increasing s until the gap 3n/s < eps.
    m2 = 3.0 * n
    s = s0
    first = True
    centred = False
    lam2_last = np.inf
    while True:
        centred = False
        for _ in range(MAX_NEWTON_PER_CENTRING):
            _phase2_derivs(L, gam, s, Z, p, c2, lb, G, Pz, g, H, zx, zg)
            for j in range(k):
                g[j] = -g[j]
            if not chol_solve(H, g, k, dx, W):
                info[0] = iters
                return FAILED
            lam2 = 0.0
            for j in range(k):
                lam2 += g[j] * dx[j]
            lam2_last = lam2
            if lam2 <= ntol:
                centred = True
                break
            alpha = 1.0
            accepted = False
            if lam2 < 0.05:
                # Quadratic region of the self-concordant objective: the full step
                # stays in the domain and decreases it; only the domain is checked.
                for j in range(k):
                    gtry[j] = gam[j] + dx[j]
                lam_from_gamma(a, Z, gtry, Ltry)
                accepted = _phase2_value(Ltry, gtry, s, p, c2, lb) < np.inf
            if not accepted:
                f0 = _phase2_value(L, gam, s, p, c2, lb)
                while alpha > 1e-12:
                    for j in range(k):
                        gtry[j] = gam[j] + alpha * dx[j]
                    lam_from_gamma(a, Z, gtry, Ltry)
                    ft = _phase2_value(Ltry, gtry, s, p, c2, lb)
                    if ft <= f0 - 0.25 * alpha * lam2:
                        accepted = True
                        break
                    alpha *= 0.5
            iters += 1
            if not accepted:
                break
            for j in range(k):
                gam[j] = gtry[j]
            for j in range(L.shape[0]):
                L[j] = Ltry[j]
            if iters >= MAX_NEWTON_TOTAL:
                break
        if first:
            for j in range(k):
                gam_warm[j] = gam[j]
            first = False
        if iters >= MAX_NEWTON_TOTAL:
            info[0] = iters
            info[2] = s
            return FAILED
        if m2 / s < eps:
            break
        if centred and s >= polish_s and kkt_polish(a, Z, p, c, c2, lb, gam, s, Ltry, gtry):
            for j in range(k):
                gam[j] = gtry[j]
            for j in range(L.shape[0]):
                L[j] = Ltry[j]
            info[0] = iters
            info[2] = s
            info[4] = 1.0
            return OPTIMAL
        if predict and centred:
            # Predictor along the central path gamma(s): on it s gamma + grad(barrier) = 0, so
            # d gamma / d(1/s) = s^2 H^-1 gamma; step from 1/s to 1/(mu s) (tangent in 1/s).
            _phase2_derivs(L, gam, s, Z, p, c2, lb, G, Pz, g, H, zx, zg)
            if chol_solve(H, gam, k, dx, W):
                alpha = (1.0 - 1.0 / mu) * s
                while alpha > 1e-12 * s:
                    for j in range(k):
                        gtry[j] = gam[j] - alpha * dx[j]
                    lam_from_gamma(a, Z, gtry, Ltry)
                    if _phase2_value(Ltry, gtry, s * mu, p, c2, lb) < np.inf:
                        for j in range(k):
                            gam[j] = gtry[j]
                        for j in range(L.shape[0]):
                            L[j] = Ltry[j]
                        break
                    alpha *= 0.5
        s *= mu
    info[0] = iters
    info[2] = s
    if not lam2_last <= FINAL_NEWTON_TOL:
        # The last centring stalled far from the central path: the gap bound 3n/s
        # does not hold, so do not claim optimality (the wrappers fall back to the SOCP).
        return FAILED
    return OPTIMAL


# ---- packed single-call and batch entry points ------------------------------------------
# Static platform data are packed in ONE float array (fewer arguments = cheaper numba
# dispatch, which matters at a few microseconds per call). Layout, for n quadrotors
# and k = 3n - 6: Pd (3n*6, -B^T (B B^T)^-1 / sc), Z (3n*k), p (3n), c, c2, lb (n each,
# normalised), lbar (n, N), phi (n, rad), d (3n, m), sc (1), G = Z_i^T Z_i (n*k*k), Pz = Z_i^T p_i (n*k).


@njit(cache=True)
def _unpack(D: np.ndarray, n: int) -> tuple[np.ndarray, ...]:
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
def allocate_one(
    U: np.ndarray, D: np.ndarray, n: int, eps: float, delta: float, gam0: np.ndarray, out: np.ndarray
) -> int:
    """Barrier allocation of one wrench U (6,) [N, N m] with packed data D (see above).

    ``out`` (out_width(n),) receives ``L (3n) [N] | gamma (k) | warm gamma (k) |
    thrust (n) | tilt (n) | thrust use (n) | tilt use (n) | violations (3) | info (5) |
    cost (1) | active flags (2n: thrust_i, joint_i) | number of active limits (1)``;
    returns the status. A limit is active when its use exceeds 1 - 1e-6.
    """
    Pd, Z, p, c, c2, lb, lbar, phi, d, sc, G, Pz = _unpack(D, n)
    N = 3 * n
    k = N - 6
    a = np.empty(N)
    for r in range(N):
        v = 0.0
        for j in range(6):
            v += Pd[r, j] * U[j]
        a[r] = v
    L = out[:N]
    gam = out[N : N + k]
    gw = out[N + k : N + 2 * k]
    o = N + 2 * k
    info = out[o + 4 * n + 3 : o + 4 * n + 8]
    st = barrier_solve(a, Z, p, c, c2, lb, G, Pz, eps, delta, gam0, L, gam, gw, info)
    if st == OPTIMAL:
        for r in range(N):
            L[r] *= sc
        out[o + 4 * n + 8] = finish(U, L, p, c, lbar, phi, d, out[o : o + 4 * n + 3])
        na = 0
        for i in range(n):
            ft = 1.0 if out[o + 2 * n + i] > 1.0 - 1e-6 else 0.0
            fj = 1.0 if (out[o + 3 * n + i] > 1.0 - 1e-6 and out[o + i] > 1e-9) else 0.0
            out[o + 4 * n + 9 + 2 * i] = ft
            out[o + 4 * n + 10 + 2 * i] = fj
            na += int(ft + fj)
        out[o + 6 * n + 9] = na
    else:
        for r in range(o, o + 4 * n + 3):
            out[r] = 0.0
        for r in range(o + 4 * n + 9, o + 6 * n + 10):
            out[r] = 0.0
        for r in range(N):
            L[r] = 0.0
        out[o + 4 * n + 8] = np.inf
    return st


@njit(cache=True, parallel=True)
def allocate_many(
    W: np.ndarray, D: np.ndarray, n: int, eps: float, delta: float, outs: np.ndarray, status: np.ndarray
) -> None:
    """:func:`allocate_one` over the rows of W (m, 6) in parallel (cold starts)."""
    m = W.shape[0]
    k = 3 * n - 6
    for i in prange(m):
        g0 = np.zeros(k)
        status[i] = allocate_one(W[i], D, n, eps, delta, g0, outs[i])
