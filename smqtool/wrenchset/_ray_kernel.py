"""Compiled (numba) ray shooting in the feasible set by smoothed-dual Newton continuation.

Problem (normalised units: forces divided by ``sc`` = max lambda_bar_i)::

    t* = max t  s.t.  U0 + t u + F s = -B Lambda,  Lambda_i in K_i

with conic dual ``t* = min Phi(w) = h(w) - w.U0`` over ``w.u = 1, F^T w = 0``
(h the closed-form support function of the feasible set, docs/conventions.md, Section 3).
The caller (:func:`smqtool.wrenchset.rays.ray_frame`) parametrises ``w = w0 + N z`` (z of dimension k <= 5,
N orthonormal, w0 orthogonal to N with ``w0.u = 1`` and ``F^T w0 = 0``, all inside range(B)).

Phi is convex but not smooth. Each sector's support function is replaced by
its Moreau-type smoothing ``h_mu(v) = max_{x in K} v.x - mu/2 |x|^2`` (gradient
``P_K(v/mu)``, the projection of the allocation kernels), which is within
``mu lb^2/2`` of h. For decreasing mu (continuation, x0.1 per stage) Newton's
method minimises the smoothed Phi in z. At a stationary point the thrusts
``x_i = P_K(v_i/mu)`` lie in their sectors and produce ``s = -B x`` on the ray
(off it by the Newton residual): ``lo = w0.(s - U0)`` is a certified lower bound
of t*, and ``hi = Phi(w)`` (exact support function) a certified upper bound.
The loop stops when ``hi - lo <= gap_tol max(1, |hi|)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from smqtool.allocation.kernels.core import chol_solve
from smqtool.allocation.kernels.dual_newton import project_lowrank

__all__ = ["bracket", "exact_phi", "polish", "ray_stage"]

#: Newton steps per smoothing stage.
_MAX_NEWTON = 20
#: Newton stops when |grad|_inf <= this (normalised): the lower-bound point is that far off the ray.
_G_TOL = 1e-13

# The kernels use scalar loops, no ``@``, no array expressions and no np.linalg: each of
# those makes numba compile its own implementation (BLAS calls, shape checks, error
# messages), which was about half of this module's first-run compile time.


@njit(cache=True)
def _dot(a: np.ndarray, b: np.ndarray, k: int) -> float:
    """``a[:k] . b[:k]``."""
    acc = 0.0
    for j in range(k):
        acc += a[j] * b[j]
    return acc


@njit(cache=True)
def _absmax(g: np.ndarray, k: int) -> float:
    """``max |g[:k]|`` (0 for k = 0)."""
    m = 0.0
    for j in range(k):
        m = max(m, abs(g[j]))
    return m


@njit(cache=True)
def _combine(w0: np.ndarray, N: np.ndarray, z: np.ndarray, out: np.ndarray) -> None:
    """``out = w0 + N z`` (6,), N (6, k)."""
    k = N.shape[1]
    for a in range(6):
        acc = w0[a]
        for j in range(k):
            acc += N[a, j] * z[j]
        out[a] = acc


@njit(cache=True)
def _evaluate(
    z: np.ndarray,
    w0: np.ndarray,
    N: np.ndarray,
    B: np.ndarray,
    P: np.ndarray,
    c: np.ndarray,
    sn: np.ndarray,
    lb: np.ndarray,
    U0: np.ndarray,
    mu: float,
    g: np.ndarray,
    H: np.ndarray,
    X: np.ndarray,
) -> tuple[float, float, float]:
    """Smoothed objective f, exact Phi(w) and lower bound ``w0.(s - U0)``; fills g, H (k, k), X (n, 3).

    Long because it is written as scalar loops without temporaries (the inner loop of every
    ray: one call per Newton step and backtracking trial).
    """
    k = N.shape[1]
    n = P.shape[0]
    w = np.empty(6)
    _combine(w0, N, z, w)
    x = np.empty(3)
    q = np.empty(6)
    v = np.empty(3)
    b1 = np.empty(6)
    b2 = np.empty(6)
    s = np.zeros(6)
    Hw = np.zeros((6, 6))
    f = 0.0
    hval = 0.0
    for i in range(n):
        c0 = 3 * i
        for m in range(3):
            acc = 0.0
            for a in range(6):
                acc -= B[a, c0 + m] * w[a]
            v[m] = acc
        rho, al, s1, s2 = project_lowrank(
            v[0] / mu, v[1] / mu, v[2] / mu, P[i, 0], P[i, 1], P[i, 2], c[i], sn[i], lb[i], x, q
        )
        f += v[0] * x[0] + v[1] * x[1] + v[2] * x[2] - 0.5 * mu * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
        hval += lb[i] * mu * rho
        X[i, 0], X[i, 1], X[i, 2] = x[0], x[1], x[2]
        for a in range(6):
            s[a] -= B[a, c0] * x[0] + B[a, c0 + 1] * x[1] + B[a, c0 + 2] * x[2]
            b1[a] = B[a, c0] * q[0] + B[a, c0 + 1] * q[1] + B[a, c0 + 2] * q[2]
            b2[a] = B[a, c0] * q[3] + B[a, c0 + 1] * q[4] + B[a, c0 + 2] * q[5]
        fa, f1, f2 = al / mu, s1 / mu, s2 / mu
        for a in range(6):
            for b in range(a + 1):
                h = f1 * b1[a] * b1[b] + f2 * b2[a] * b2[b]
                if fa != 0.0:
                    h += fa * (B[a, c0] * B[b, c0] + B[a, c0 + 1] * B[b, c0 + 1] + B[a, c0 + 2] * B[b, c0 + 2])
                Hw[a, b] += h
    for a in range(6):
        for b in range(a):
            Hw[b, a] = Hw[a, b]
    wU = 0.0
    low = 0.0
    for a in range(6):
        wU += w[a] * U0[a]
        s[a] -= U0[a]
        low += w0[a] * s[a]
    for j in range(k):
        acc = 0.0
        for a in range(6):
            acc += N[a, j] * s[a]
        g[j] = acc
    for j in range(k):
        for l in range(k):
            acc = 0.0
            for a in range(6):
                for b in range(6):
                    acc += N[a, j] * Hw[a, b] * N[b, l]
            H[j, l] = acc
    return f - wU, hval - wU, low


@njit(cache=True)
def exact_phi(
    w: np.ndarray, B: np.ndarray, P: np.ndarray, c: np.ndarray, sn: np.ndarray, lb: np.ndarray, U0: np.ndarray
) -> float:
    """``Phi(w) = h(w) - w.U0`` with the closed-form support function (normalised units)."""
    n = P.shape[0]
    h = 0.0
    for i in range(n):
        v0 = v1 = v2 = 0.0
        for a in range(6):
            v0 -= B[a, 3 * i] * w[a]
            v1 -= B[a, 3 * i + 1] * w[a]
            v2 -= B[a, 3 * i + 2] * w[a]
        t = P[i, 0] * v0 + P[i, 1] * v1 + P[i, 2] * v2
        nv = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        sp = np.sqrt(max(nv * nv - t * t, 0.0))
        if t >= nv * c[i]:
            h += lb[i] * nv
        else:
            h += lb[i] * max(t * c[i] + sp * sn[i], 0.0)
    return h - _dot(w, U0, 6)


@njit(cache=True)
def ray_stage(
    w0: np.ndarray,
    N: np.ndarray,
    B: np.ndarray,
    P: np.ndarray,
    c: np.ndarray,
    sn: np.ndarray,
    lb: np.ndarray,
    U0: np.ndarray,
    mu: float,
    z: np.ndarray,
    X: np.ndarray,
) -> tuple[float, float, float, float, int]:
    """Minimise the smoothed Phi for one mu by regularised Newton (normalised units).

    Long because the Newton loop, its Levenberg-Marquardt regularisation and the Armijo
    backtracking are kept in one compiled function (no per-step dispatch).

    Parameters
    ----------
    w0 : ndarray, shape (6,)
    N : ndarray, shape (6, k)
    B : ndarray, shape (6, 3n)
    P : ndarray, shape (n, 3)
        Unit joint axes.
    c, sn, lb : ndarray, shape (n,)
        cos, sin of the half-angles; normalised thrust bounds.
    U0 : ndarray, shape (6,)
        Start of the ray (normalised).
    mu : float
        Smoothing parameter.
    z : ndarray, shape (k,)
        Start point on input; the last iterate on output.
    X : ndarray, shape (n, 3)
        Receives the thrusts (normalised) ``P_K(v_i / mu)`` at the last iterate.

    Returns
    -------
    low : float
        ``w0.(s - U0)`` at the last iterate (a lower bound when ``gmax`` is small).
    hi : float
        Smallest exact ``Phi(w)`` met (a certified upper bound).
    gmax : float
        ``|grad|_inf`` at the last iterate: how far (normalised) its point s is off the ray.
    f : float
        Smoothed objective at the last iterate (below -1e8: unbounded, the line misses the set).
    steps : int
        Newton steps taken.
    """
    k = N.shape[1]
    g = np.zeros(k)
    H = np.zeros((k, k))
    g2 = np.zeros(k)
    H2 = np.zeros((k, k))
    X2 = np.zeros((X.shape[0], 3))
    W = np.zeros((k, k))
    dz = np.zeros(k)
    zt = np.zeros(k)
    f, hi, low = _evaluate(z, w0, N, B, P, c, sn, lb, U0, mu, g, H, X)
    steps = 0
    # round-off floor of the gradient grows like 1/mu (the Hessian of the smoothed terms)
    gtol = min(max(_G_TOL, 1e-16 / mu), 1e-11)
    for _it in range(_MAX_NEWTON):
        gmax = _absmax(g, k)
        if gmax <= gtol or f < -1e8:
            break
        # Levenberg-Marquardt regularisation ~ |g|: steps stay bounded along the flat
        # directions of Phi (a face of normals at the hit point) and Newton stays superlinear.
        tr = 0.0
        for j in range(k):
            tr += H[j, j]
        reg = 1e-14 * (1.0 + tr) + np.sqrt(_dot(g, g, k))
        for j in range(k):
            H[j, j] += reg
        if not chol_solve(H, g, k, dz, W):
            break
        slope = -_dot(g, dz, k)
        step = 1.0
        accepted = False
        for _bt in range(40):
            for j in range(k):
                zt[j] = z[j] - step * dz[j]
            ft, upt, lowt = _evaluate(zt, w0, N, B, P, c, sn, lb, U0, mu, g2, H2, X2)
            if ft <= f + 1e-4 * step * slope + 1e-15 * abs(f):
                accepted = True
                break
            step *= 0.5
        steps += 1
        if not accepted:
            break
        f, low = ft, lowt
        hi = min(hi, upt)
        for j in range(k):
            z[j] = zt[j]
            g[j] = g2[j]
            for l in range(k):
                H[j, l] = H2[j, l]
        for i in range(X.shape[0]):
            for m in range(3):
                X[i, m] = X2[i, m]
    return low, hi, _absmax(g, k), f, steps


@njit(cache=True)
def _add_row(rows: np.ndarray, r: int, B: np.ndarray, c0: int, m0: float, m1: float, m2: float) -> None:
    """``rows[r] = m B_i^T`` (6,): the row of ``v_i.m = -(B_i m).w`` for thrust columns c0..c0+2 of B."""
    for a in range(6):
        rows[r, a] = m0 * B[a, c0] + m1 * B[a, c0 + 1] + m2 * B[a, c0 + 2]


@njit(cache=True)
def _gram(rows: np.ndarray, N: np.ndarray, w0: np.ndarray, wgt: float, M: np.ndarray, rhs: np.ndarray) -> None:
    """``M += wgt A^T A`` and ``rhs -= wgt A^T b`` with ``A = rows N`` (cnt, k), ``b = rows w0``, rows (cnt, 6).

    Takes the used rows as a slice, not a count: a count that starts as the constant 0 would be
    typed ``Literal[int](0)`` first and make numba compile this kernel twice.
    """
    k = N.shape[1]
    cnt = rows.shape[0]
    A = np.empty(k)
    G = np.zeros((k, k))
    g = np.zeros(k)
    for r in range(cnt):
        for j in range(k):
            acc = 0.0
            for a in range(6):
                acc += rows[r, a] * N[a, j]
            A[j] = acc
        b = 0.0
        for a in range(6):
            b += rows[r, a] * w0[a]
        for j in range(k):
            for l in range(k):
                G[j, l] += A[j] * A[l]
            g[j] += A[j] * b
    for j in range(k):
        for l in range(k):
            M[j, l] += wgt * G[j, l]
        rhs[j] -= wgt * g[j]


@njit(cache=True)
def polish(
    w0: np.ndarray, N: np.ndarray, B: np.ndarray, P: np.ndarray, c: np.ndarray, lb: np.ndarray, X: np.ndarray
) -> np.ndarray:
    """A normal at the lower-bound point from its active structure (for an exact upper bound).

    Each thrust x_i of the point fixes which directions ``v_i = -B_i^T w`` may take for x_i
    to maximise ``v_i.x`` over K_i. Where h_{K_i} has a kink the equation is kept exactly
    (interior thrust: ``v_i = 0``; on the cone surface below the bound: v_i orthogonal to the
    generator); where it is smooth it is met in least squares (on the sphere: v_i parallel to
    x_i; on the cone surface: v_i orthogonal to the tangent ``m = p x h``). The error of Phi
    at the result is then quadratic in the error of X. Returns ``w = w0 + N z`` (6,).

    Long because the three cases of a thrust share its scalars (written out, see the top of the module).
    """
    n = P.shape[0]
    k = N.shape[1]
    hard = np.zeros((3 * n, 6))
    soft = np.zeros((2 * n, 6))
    nh = 0
    ns = 0
    tol = 1e-10
    for i in range(n):
        c0 = 3 * i
        x0, x1, x2 = X[i, 0], X[i, 1], X[i, 2]
        nx = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        if nx <= tol * lb[i]:
            continue  # apex: v_i anywhere in the polar cone
        p0, p1, p2 = P[i, 0], P[i, 1], P[i, 2]
        e0, e1, e2 = x0 / nx, x1 / nx, x2 / nx
        on_sphere = nx >= lb[i] * (1 - tol)
        px = p0 * x0 + p1 * x1 + p2 * x2
        q0, q1, q2 = x0 - px * p0, x1 - px * p1, x2 - px * p2  # x minus its part along p
        npp = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
        if px <= nx * c[i] * (1 + tol) and npp > tol * nx:
            h0, h1, h2 = q0 / npp, q1 / npp, q2 / npp
            _add_row(soft, ns, B, c0, p1 * h2 - p2 * h1, p2 * h0 - p0 * h2, p0 * h1 - p1 * h0)  # p x h
            ns += 1
            if not on_sphere:
                _add_row(hard, nh, B, c0, e0, e1, e2)
                nh += 1
        elif on_sphere:
            r0, r1, r2 = (p0, p1, p2) if abs(e0 * p0 + e1 * p1 + e2 * p2) < 0.9 else (1.0, 0.0, 0.0)
            t0, t1, t2 = e1 * r2 - e2 * r1, e2 * r0 - e0 * r2, e0 * r1 - e1 * r0  # e x ref
            nt = np.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
            t0, t1, t2 = t0 / nt, t1 / nt, t2 / nt
            _add_row(soft, ns, B, c0, t0, t1, t2)
            _add_row(soft, ns + 1, B, c0, e1 * t2 - e2 * t1, e2 * t0 - e0 * t2, e0 * t1 - e1 * t0)  # e x t
            ns += 2
        else:
            _add_row(hard, nh, B, c0, 1.0, 0.0, 0.0)
            _add_row(hard, nh + 1, B, c0, 0.0, 1.0, 0.0)
            _add_row(hard, nh + 2, B, c0, 0.0, 0.0, 1.0)
            nh += 3
    # hard rows by a penalty 1e8 (met to ~1e-8 of the soft residual), Tikhonov 1e-14: one k x k solve
    M = np.zeros((k, k))
    rhs = np.zeros(k)
    _gram(hard[:nh], N, w0, 1e8, M, rhs)
    _gram(soft[:ns], N, w0, 1.0, M, rhs)
    tr = 0.0
    for j in range(k):
        tr += M[j, j]
    for j in range(k):
        M[j, j] += 1e-14 * (1.0 + tr)
    z0 = np.zeros(k)
    W = np.zeros((k, k))
    if not chol_solve(M, rhs, k, z0, W):
        z0[:] = 0.0
    w = np.empty(6)
    _combine(w0, N, z0, w)
    return w


@njit(cache=True)
def bracket(
    w0: np.ndarray,
    N: np.ndarray,
    B: np.ndarray,
    P: np.ndarray,
    c: np.ndarray,
    sn: np.ndarray,
    lb: np.ndarray,
    U0: np.ndarray,
    w_start: np.ndarray,
    gap_tol: float,
    lo_tol: float,
    max_stages: int,
    mu0: float,
    w_out: np.ndarray,
) -> tuple[float, float, int]:
    """Bracket ``(lo, hi, steps)`` of the ray length (normalised units); w_out receives the normal.

    ``w0, N``: the frame of the ray (module docstring, from :func:`smqtool.wrenchset.rays.ray_frame`).
    ``lo = hi = -inf`` when the line misses the set; ``w_start`` (6,) warm-starts the normal
    (zeros: cold). Continuation over mu = mu0, mu0/10, ... (see the module docstring); after
    each stage whose point is on the ray to ``lo_tol``, the upper bound is polished from its
    active structure (:func:`polish`).
    """
    k = N.shape[1]
    z = np.empty(k)
    for j in range(k):
        acc = 0.0
        for a in range(6):
            acc += N[a, j] * w_start[a]
        z[j] = acc
    X = np.zeros((P.shape[0], 3))
    lo, hi = -np.inf, np.inf
    _combine(w0, N, z, w_out)
    steps = 0
    mu = mu0
    for _stage in range(max_stages):
        low, up, gmax, f, st = ray_stage(w0, N, B, P, c, sn, lb, U0, mu, z, X)
        steps += st
        if f < -1e8 or up < -1e-12:
            _combine(w0, N, z, w_out)
            return -np.inf, -np.inf, steps
        if up < hi:
            hi = up
            _combine(w0, N, z, w_out)
        if gmax <= lo_tol and low > lo:
            lo = low
        if gmax <= 1e3 * lo_tol:
            wp = polish(w0, N, B, P, c, lb, X)
            hp = exact_phi(wp, B, P, c, sn, lb, U0)
            if hp < hi:
                hi = hp
                for a in range(6):
                    w_out[a] = wp[a]
        if hi - lo <= gap_tol * max(1.0, abs(hi)):
            break
        mu *= 0.1
    return lo, hi, steps
