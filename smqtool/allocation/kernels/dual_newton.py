"""Compiled (numba) semismooth Newton on the Lagrange dual of (9)-(12): projection, dual function, Newton loop.

Problem (normalised units: forces divided by ``sc`` = max lambda_bar_i)::

    min 1/2 |L|^2   s.t.   Bt L = -Ut,   L_i in K_i = {x : p_i.x >= cos(phi_i)|x|, |x| <= lb_i}

with ``Bt = T B``, ``Ut = T U / sc`` and ``T = Sigma_r^-1 W_r^T`` from the SVD
``B = W Sigma V^T`` (r = rank B), so ``Bt = V_r^T`` has orthonormal rows: the
same constraint as (10), rows recombined, for the component of U in range(B).
The component along null(B^T) (rank-5 designs: rotation about the bar, Eq.
(16)) cannot be produced at all and is checked first. Arrays are stored with 6
rows, rows r..5 zero, so one code serves every rank. The dual in z (6,) is

    max_z g(z) = z.Ut - sum_i phi_i(v_i),   v_i = -Bt_i^T z,
    phi_i(v) = max_{x in K_i} (v.x - 1/2 |x|^2) = v.P_i(v) - 1/2 |P_i(v)|^2,

where ``P_i`` is the Euclidean projection onto K_i. g is concave with a
Lipschitz gradient ``grad g = Ut + Bt L(z)``, ``L_i(z) = P_i(v_i)``, i.e. the
residual of (10). Since K_i is a closed convex cone C_i cut by a ball centred
at its apex, ``P_i = P_ball o P_{C_i}`` (a known property of projections onto
a cone intersected with a centred ball), both in closed form, and the support
function of K_i is ``lb_i |P_{C_i}(v)|``.

Newton steps ``dz = (H + mu I)^-1 grad g`` with the generalised Hessian
``H = sum_i Bt_i J_i Bt_i^T`` (J_i an element of the Clarke Jacobian of P_i)
and an Armijo backtracking line search on g. The iterate is optimal when
``|grad g|_inf <= tol``: then ``L(z)`` lies in every K_i (to round-off: it is a
projection), satisfies (10) to tol and minimises the Lagrangian at z, so it is
the optimum of (9)-(12). When U is not in the feasible set, g is unbounded
above and the iterates run off along a separating direction; z certifies
infeasibility as soon as ``z.Ut - sum_i lb_i |P_{C_i}(v_i)| > cert_tol |z|``
(z then separates U from the feasible set: ``z.U`` exceeds the support
function of -B K in direction T^T z).

Status codes are those of :mod:`smqtool.allocation.kernels.core`; wrenches that
neither converge nor certify within the iteration budget (within about
cert_tol of the boundary of the feasible set) end with BOUNDARY.
"""

from __future__ import annotations

import numpy as np

from smqtool.allocation.kernels.core import BOUNDARY, FAILED, INFEASIBLE, OPTIMAL, chol_solve, jit_inline, jit_kernel

__all__ = [
    "DUAL_MAX_ITER",
    "OFF_RANGE_TOL",
    "STALL_TOL",
    "dual_solve",
    "evaluate",
    "norm6",
    "project",
    "project_lowrank",
    "start_check",
]

#: Newton iterations allowed per wrench.
DUAL_MAX_ITER = 60
#: Backtracking steps allowed per Newton step (and regularisation).
DUAL_MAX_BACKTRACK = 30
#: Regularisation mu = DUAL_MU_FACTOR |residual| of the Newton system (Levenberg-Marquardt style).
DUAL_MU_FACTOR = 1e-3
#: Regularisations tried per Newton iteration (mu x 1e3 each) before giving up.
DUAL_MU_RETRIES = 4
#: A solve that stalls (no acceptable step) or runs out of iterations still counts as converged
#: below this residual (normalised transformed units); its answer is then exactly optimal for a
#: wrench within the residual of U, and the row is checked in physical units (``finish_row``).
STALL_TOL = 1e-10
#: Largest component of U along null(B^T) still treated as zero [N, N m] (as the S2Q closed form);
#: :func:`smqtool.allocation.dual.pack_dual` adds what the dropped singular values can produce.
OFF_RANGE_TOL = 1e-9


@jit_inline
def project_lowrank(
    v0: float,
    v1: float,
    v2: float,
    p0: float,
    p1: float,
    p2: float,
    c: float,
    sn: float,
    lb: float,
    x: np.ndarray,
    q: np.ndarray,
) -> tuple[float, float, float, float]:
    """Projection of v onto K = {x : p.x >= c |x|, |x| <= lb}, with its Jacobian in low-rank form.

    Parameters
    ----------
    v0, v1, v2 : float
        The point v (normalised force units).
    p0, p1, p2 : float
        The unit joint axis p.
    c, sn : float
        cos(phi), sin(phi) of the cone's half-angle phi (designs have 0 < phi < pi/2; the
        formulas also hold at pi/2, a half-space).
    lb : float
        Radius of the ball (normalised thrust bound).
    x : ndarray, shape (3,)
        Receives P_K(v).
    q : ndarray, shape (6,)
        Receives two unit vectors q1 = q[:3], q2 = q[3:] of the Jacobian below.

    Returns
    -------
    rho : float
        ``|P_C(v)|``, the norm of the projection onto the cone alone (the
        support function of K in direction v is ``lb`` times it).
    a, s1, s2 : float
        The Jacobian (an element of the Clarke Jacobian, the derivative wherever
        P_K is differentiable) is ``a I + s1 q1 q1^T + s2 q2 q2^T``. By region:
        interior ``I``; sphere ``lb/|v| (I - u u^T)``, u = v/|v|; cone surface
        ``e e^T + (alpha sn/|w|) m m^T`` with the generator e = c p + sn h,
        ``h = w/|w|`` (w = v - (p.v) p), ``m = p x h`` and ``alpha = e.v``; rim
        (cone surface and sphere) ``(lb sn/|w|) m m^T``; apex (polar cone) 0.
    """
    t = p0 * v0 + p1 * v1 + p2 * v2
    w0, w1, w2 = v0 - t * p0, v1 - t * p1, v2 - t * p2
    s = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    if s * c <= t * sn:  # inside the cone
        rho = np.sqrt(t * t + s * s)
        if rho <= lb:
            x[0], x[1], x[2] = v0, v1, v2
            return rho, 1.0, 0.0, 0.0
        f = lb / rho  # on the sphere
        x[0], x[1], x[2] = f * v0, f * v1, f * v2
        q[0], q[1], q[2] = v0 / rho, v1 / rho, v2 / rho
        return rho, f, -f, 0.0
    alpha = t * c + s * sn
    if alpha <= 0.0:  # in the polar cone: projects to the apex
        x[0], x[1], x[2] = 0.0, 0.0, 0.0
        return 0.0, 0.0, 0.0, 0.0
    # onto the cone's surface, along the generator e (s > 0 here)
    h0, h1, h2 = w0 / s, w1 / s, w2 / s
    e0, e1, e2 = c * p0 + sn * h0, c * p1 + sn * h1, c * p2 + sn * h2
    m0, m1, m2 = p1 * h2 - p2 * h1, p2 * h0 - p0 * h2, p0 * h1 - p1 * h0
    q[3], q[4], q[5] = m0, m1, m2
    if alpha <= lb:
        x[0], x[1], x[2] = alpha * e0, alpha * e1, alpha * e2
        q[0], q[1], q[2] = e0, e1, e2
        return alpha, 0.0, 1.0, alpha * sn / s
    x[0], x[1], x[2] = lb * e0, lb * e1, lb * e2  # on the rim
    q[0], q[1], q[2] = e0, e1, e2
    return alpha, 0.0, 0.0, lb * sn / s


@jit_kernel
def project(
    v0: float, v1: float, v2: float, p: np.ndarray, c: float, sn: float, lb: float, x: np.ndarray, J: np.ndarray
) -> float:
    """:func:`project_lowrank` with the Jacobian as a dense matrix J (3, 3); returns ``|P_C(v)|``."""
    q = np.zeros(6)
    rho, a, s1, s2 = project_lowrank(v0, v1, v2, p[0], p[1], p[2], c, sn, lb, x, q)
    for i in range(3):
        for j in range(3):
            J[i, j] = s1 * q[i] * q[j] + s2 * q[3 + i] * q[3 + j]
        J[i, i] += a
    return rho


@jit_inline
def _rank1(H: np.ndarray, Bt: np.ndarray, c0: int, q: np.ndarray, o: int, s: float, b: np.ndarray) -> None:
    """``H += s (Bt_i q)(Bt_i q)^T`` (lower triangle) with q = q[o:o+3] and Bt_i = Bt[:, c0:c0+3]."""
    for a in range(6):
        b[a] = Bt[a, c0] * q[o] + Bt[a, c0 + 1] * q[o + 1] + Bt[a, c0 + 2] * q[o + 2]
    for a in range(6):
        sa = s * b[a]
        for k in range(a + 1):
            H[a, k] += sa * b[k]


@jit_inline
def evaluate(
    z: np.ndarray,
    Ut: np.ndarray,
    Bt: np.ndarray,
    Hi: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    sn: np.ndarray,
    lb: np.ndarray,
    L: np.ndarray,
    r: np.ndarray,
    H: np.ndarray,
    want_h: bool,
    x: np.ndarray,
    q: np.ndarray,
    b: np.ndarray,
) -> tuple[float, float]:
    """g(z), the support sum ``sum lb_i |P_C(v_i)|``; fills L = L(z) (3n,), r = grad g (6,) and H if asked.

    ``H = sum_i Bt_i J_i Bt_i^T`` (lower triangle) from the low-rank Jacobians, with
    ``Hi[i] = Bt_i Bt_i^T`` precomputed. x (3,), q (6,), b (6,): work arrays.
    """
    n = p.shape[0]
    g = 0.0
    for a in range(6):
        r[a] = Ut[a]
        g += z[a] * Ut[a]
    if want_h:
        for a in range(6):
            for k in range(a + 1):
                H[a, k] = 0.0
    sup = 0.0
    for i in range(n):
        c0 = 3 * i
        v0 = 0.0
        v1 = 0.0
        v2 = 0.0
        for a in range(6):
            v0 -= Bt[a, c0] * z[a]
            v1 -= Bt[a, c0 + 1] * z[a]
            v2 -= Bt[a, c0 + 2] * z[a]
        rho, aa, s1, s2 = project_lowrank(v0, v1, v2, p[i, 0], p[i, 1], p[i, 2], c[i], sn[i], lb[i], x, q)
        sup += lb[i] * rho
        L[c0], L[c0 + 1], L[c0 + 2] = x[0], x[1], x[2]
        g -= v0 * x[0] + v1 * x[1] + v2 * x[2] - 0.5 * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
        for a in range(6):
            r[a] += Bt[a, c0] * x[0] + Bt[a, c0 + 1] * x[1] + Bt[a, c0 + 2] * x[2]
        if want_h:
            if aa != 0.0:
                for a in range(6):
                    for k in range(a + 1):
                        H[a, k] += aa * Hi[i, a, k]
            if s1 != 0.0:
                _rank1(H, Bt, c0, q, 0, s1, b)
            if s2 != 0.0:
                _rank1(H, Bt, c0, q, 3, s2, b)
    return g, sup


@jit_inline
def norm6(v: np.ndarray) -> float:
    """Euclidean norm of v (6,) without overflow or underflow of the squares."""
    amax = 0.0
    for a in range(6):
        amax = max(amax, abs(v[a]))
    if amax == 0.0:
        return 0.0
    acc = 0.0
    for a in range(6):
        t = v[a] / amax
        acc += t * t
    return amax * np.sqrt(acc)


@jit_inline
def start_check(L: np.ndarray, p: np.ndarray, c: np.ndarray, sn: np.ndarray, lb: np.ndarray) -> tuple[bool, float]:
    """Is the minimum-norm start L (3n,) inside every K_i, and ``sum_i lb_i |P_{C_i}(L_i)|`` (its support sum)."""
    n = p.shape[0]
    inside = True
    sup = 0.0
    for i in range(n):
        x0, x1, x2 = L[3 * i], L[3 * i + 1], L[3 * i + 2]
        t = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        nx2 = x0 * x0 + x1 * x1 + x2 * x2
        w0, w1, w2 = x0 - t * p[i, 0], x1 - t * p[i, 1], x2 - t * p[i, 2]
        s = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)  # as in project_lowrank (no cancellation)
        if s * c[i] <= t * sn[i]:
            sup += lb[i] * np.sqrt(nx2)
            if nx2 > lb[i] * lb[i]:
                inside = False
        else:
            inside = False
            sup += lb[i] * max(t * c[i] + s * sn[i], 0.0)
    return inside, sup


@jit_inline
def dual_solve(
    Ut: np.ndarray,
    Bt: np.ndarray,
    Hi: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    sn: np.ndarray,
    lb: np.ndarray,
    tol: float,
    cert_tol: float,
    z: np.ndarray,
    L: np.ndarray,
    info: np.ndarray,
) -> int:
    """Semismooth Newton on the dual from z (6,) (overwritten with the last iterate).

    Fills L (3n,) with L(z) (normalised) and ``info = [iterations, |grad g|_inf,
    certificate margin / |z|]``; returns OPTIMAL, INFEASIBLE, BOUNDARY or FAILED.
    About 100 lines long: the Newton loop, its line search and its regularisation retries share
    the work arrays of one allocation (split, they would be passed between kernels).
    """
    N = L.shape[0]
    wk = np.empty(4 * 6 + 3 * 36 + N + 15)  # one allocation per solve
    r, dz, zt, rt = wk[0:6], wk[6:12], wk[12:18], wk[18:24]
    H = wk[24:60].reshape(6, 6)
    W = wk[60:96].reshape(6, 6)
    Ht = wk[96:132].reshape(6, 6)
    Lt = wk[132 : 132 + N]
    o = 132 + N
    x = wk[o : o + 3]
    q = wk[o + 3 : o + 9]
    b6 = wk[o + 9 : o + 15]
    g, sup = evaluate(z, Ut, Bt, Hi, p, c, sn, lb, L, r, H, True, x, q, b6)
    info[2] = 0.0
    for it in range(DUAL_MAX_ITER + 1):
        res = 0.0
        for a in range(6):
            res = max(res, abs(r[a]))
        info[0] = it
        info[1] = res
        if res <= tol:
            return OPTIMAL
        nz = norm6(z)
        if nz > 0.0:
            m = 0.0
            for a in range(6):
                m += z[a] * Ut[a]
            m = (m - sup) / nz
            info[2] = m
            if m > cert_tol:
                return INFEASIBLE
        if it == DUAL_MAX_ITER:
            return OPTIMAL if res <= STALL_TOL else BOUNDARY
        # regularised Newton step (H + mu I) dz = r, mu ~ |r| (Levenberg-Marquardt style:
        # H is singular when quadrotors sit at their apex, J_i = 0). When no step along dz is
        # accepted, the step overshoots along a near-flat direction of the dual (H nearly
        # singular, a kink of g close by): mu grows by 1e3 and the step is recomputed.
        mu = min(1e-2, max(1e-14, DUAL_MU_FACTOR * res))
        for a in range(6):
            for b in range(a):
                H[b, a] = H[a, b]
            H[a, a] += mu
        accepted = False
        gt, supt = g, sup
        for _ in range(DUAL_MU_RETRIES):
            if not chol_solve(H, r, 6, dz, W):
                return FAILED
            slope = 0.0
            for a in range(6):
                slope += r[a] * dz[a]
            step = 1.0
            for _ in range(DUAL_MAX_BACKTRACK):
                for a in range(6):
                    zt[a] = z[a] + step * dz[a]
                gt, supt = evaluate(zt, Ut, Bt, Hi, p, c, sn, lb, Lt, rt, Ht, True, x, q, b6)
                rest = 0.0
                for a in range(6):
                    rest = max(rest, abs(rt[a]))
                # Armijo on g, or (near the optimum, where g is flat to round-off) a halved residual
                if gt >= g + 1e-4 * step * slope or rest <= 0.5 * res:
                    accepted = True
                    break
                step *= 0.5
            if accepted:
                break
            for a in range(6):
                H[a, a] += 999.0 * mu
            mu *= 1000.0
        if not accepted:  # no ascent possible at round-off level
            return OPTIMAL if res <= STALL_TOL else BOUNDARY
        g, sup = gt, supt
        for a in range(6):
            z[a] = zt[a]
            r[a] = rt[a]
            for b in range(6):
                H[a, b] = Ht[a, b]
        for a in range(N):
            L[a] = Lt[a]
    return BOUNDARY
