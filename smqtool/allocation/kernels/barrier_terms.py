"""Compiled (numba) objective terms of the barrier method (Section IV-B, Eqs. (23)-(26)): values and derivatives.

Phase II minimises ``s/2 |gamma|^2 - sum_i [log q_i + log r_i]`` with
``q_i = (p_i.L_i)^2 - cos^2 phi_i |L_i|^2 = -C_{1,i}`` restricted to the right
nappe ``p_i.L_i > 0`` (the SOC form (2) of the joint limit, ``docs/conventions.md``
Section 1) and ``r_i = lambda_bar_i^2 - |L_i|^2 = -C_{2,i}`` (Eq. (26) with the
erratum of ``docs/conventions.md`` Section 4). Phase I minimises t subject to the
smoothed limits ``f_j(gamma) <= t``. Units and notation as in
:mod:`smqtool.allocation.kernels.barrier`.
"""

from __future__ import annotations

import numpy as np

from smqtool.allocation.kernels.core import jit_kernel

__all__ = ["phase1_derivs", "phase1_terms", "phase1_value", "phase2_derivs", "phase2_value"]


@jit_kernel
def phase2_value(L: np.ndarray, gam: np.ndarray, s: float, p: np.ndarray, c2: np.ndarray, lb: np.ndarray) -> float:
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


@jit_kernel
def phase2_derivs(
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


@jit_kernel
def phase1_terms(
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


@jit_kernel
def phase1_value(fvals: np.ndarray, t: float, s: float) -> float:
    val = s * t
    for j in range(fvals.shape[0]):
        sl = t - fvals[j]
        if sl <= 0.0:
            return np.inf
        val -= np.log(sl)
    return val


@jit_kernel
def phase1_derivs(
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
