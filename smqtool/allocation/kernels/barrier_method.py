"""Compiled (numba) barrier method of the paper (Section IV-B): Phase I, Phase II, active-set step and polish.

Units and notation as in :mod:`smqtool.allocation.kernels.barrier`; the
objective terms are in :mod:`smqtool.allocation.kernels.barrier_terms` and the
KKT solves in :mod:`smqtool.allocation.kernels.barrier_kkt`.
"""

from __future__ import annotations

import numpy as np

from smqtool.allocation.kernels.barrier_kkt import kkt_from_violations, kkt_polish
from smqtool.allocation.kernels.barrier_terms import (
    phase1_derivs,
    phase1_terms,
    phase1_value,
    phase2_derivs,
    phase2_value,
)
from smqtool.allocation.kernels.core import (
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
    jit_kernel,
    lam_from_gamma,
    strict_margin,
)

__all__ = ["barrier_solve"]


@jit_kernel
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

    A long compiled function (about 250 lines) on purpose: Phase I and Phase II share the
    work arrays allocated once at the top (a split would pass some twenty arrays between
    kernels), and numba compiles it as one frame.

    Parameters
    ----------
    a : (3n,) Lambda^dagger. Z : (3n, k). p, c, c2, lb : see module docstring.
    G, Pz : (n, k, k), (n, k)
        ``Z_i^T Z_i`` and ``Z_i^T p_i`` (precomputed, see :func:`phase2_derivs`).
    eps : float
        Target duality gap of the barrier method: stop when 3n/s < eps.
    delta : float
        Norm smoothing of Phase I (see :func:`phase1_terms`).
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
        t = phase1_terms(L, 0.0, p, c, lb, delta, fvals) + 1.0
        s = s1
        found = False
        while True:
            centred1 = False
            for _ in range(MAX_NEWTON_PER_CENTRING):
                phase1_derivs(L, t, s, Z, p, c, fvals, delta, G, Pz, g, H, zx, zc, zb)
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
                f0 = phase1_value(fvals, t, s)
                alpha = 1.0
                accepted = False
                while alpha > 1e-12:
                    for j in range(k):
                        gtry[j] = gam[j] + alpha * dx[j]
                    ttry: float = t + alpha * float(dx[k])
                    lam_from_gamma(a, Z, gtry, Ltry)
                    phase1_terms(Ltry, ttry, p, c, lb, delta, ftry)
                    ft = phase1_value(ftry, ttry, s)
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
            phase2_derivs(L, gam, s, Z, p, c2, lb, G, Pz, g, H, zx, zg)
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
                accepted = phase2_value(Ltry, gtry, s, p, c2, lb) < np.inf
            if not accepted:
                f0 = phase2_value(L, gam, s, p, c2, lb)
                while alpha > 1e-12:
                    for j in range(k):
                        gtry[j] = gam[j] + alpha * dx[j]
                    lam_from_gamma(a, Z, gtry, Ltry)
                    ft = phase2_value(Ltry, gtry, s, p, c2, lb)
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
            phase2_derivs(L, gam, s, Z, p, c2, lb, G, Pz, g, H, zx, zg)
            if chol_solve(H, gam, k, dx, W):
                alpha = (1.0 - 1.0 / mu) * s
                while alpha > 1e-12 * s:
                    for j in range(k):
                        gtry[j] = gam[j] - alpha * dx[j]
                    lam_from_gamma(a, Z, gtry, Ltry)
                    if phase2_value(Ltry, gtry, s * mu, p, c2, lb) < np.inf:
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
