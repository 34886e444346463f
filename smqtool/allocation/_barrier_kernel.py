"""Compiled (numba) barrier method of the paper (Section IV-B, Eqs. (23)-(26)): Phase I and Phase II.

Phase II minimises ``s/2 |gamma|^2 - sum_i [log q_i + log r_i]`` with
``q_i = (p_i.L_i)^2 - cos^2 phi_i |L_i|^2 = -C_{1,i}`` restricted to the right
nappe ``p_i.L_i > 0`` (the SOC form (2) of the joint limit, NOTES.md Section 1)
and ``r_i = lambda_bar_i^2 - |L_i|^2 = -C_{2,i}`` (Eq. (26) with the NOTES.md
Section 4 erratum). Units and notation as in :mod:`smqtool.allocation._kernels`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from smqtool.allocation._kkt import kkt_from_violations, kkt_polish
from smqtool.allocation._nbcore import (
    BOUNDARY,
    FAILED,
    FINAL_NEWTON_TOL,
    INFEASIBLE,
    MAX_NEWTON_PER_CENTRING,
    MAX_NEWTON_TOTAL,
    MU,
    NEWTON_TOL,
    OPTIMAL,
    POLISH_S,
    S0,
    chol_solve,
    lam_from_gamma,
    strict_margin,
)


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
    mu, s0, ntol : float
        Growth factor of s, Phase II start value of s, centring tolerance on the
        squared Newton decrement (defaults :data:`MU`, :data:`S0`, :data:`NEWTON_TOL`).
    s1 : float
        Phase I start value of its barrier parameter.
    predict : bool
        Take the central-path predictor step between Phase II centrings.
    polish_s : float
        Try the KKT polish after centrings with s >= polish_s (inf: never).
    try_guess : bool
        Try the active-set step before Phase I (False: the paper's method alone).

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
    if try_guess and kkt_from_violations(a, Z, p, c, c2, lb, G, Pz, L, gam):
        for j in range(k):
            gam_warm[j] = 0.0  # no interior point computed: the next call starts from gamma = 0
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
        if centred and s >= polish_s and kkt_polish(a, Z, p, c, c2, lb, G, Pz, gam, s, Ltry, gtry):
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
