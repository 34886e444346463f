"""Shared compiled (numba) core of the allocation kernels: status codes, tolerances, dense solves, row figures.

Notation and units are those of the kernels (normalised forces ``Lambda / sc``
with ``sc`` = max lambda_bar_i; the barrier's ``Lambda = a + Z gamma``). Every
kernel is compiled with ``error_model="numpy"``: a division by zero gives
inf/NaN instead of raising inside a parallel loop, and :func:`finish_row` then
rejects the row (a non-finite or out-of-tolerance answer is never OPTIMAL).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from smqtool.allocation.kernels.layout import cost_at, count_at, flags_at, thrust_at, viol_at

#: Kernel status codes (the Python wrappers map them to :class:`~smqtool.allocation.result.AllocationStatus`).
#: BOUNDARY: undecided near the boundary of the feasible set; FAILED: numerical trouble; both are handed
#: to the SOCP, as is INACCURATE: an answer that missed the tolerances of :func:`finish_row`.
#: TOO_LARGE: a wrench beyond any possible thrust (infeasible, see :func:`beyond_thrust`; no solve).
#: OUT_OF_RANGE: a wrench with a component no allocation produces (closed form; infeasible).
OPTIMAL, INFEASIBLE, BOUNDARY, FAILED, INACCURATE, TOO_LARGE, OUT_OF_RANGE = 0, 1, 2, 3, 4, 5, 6

#: Documented accuracy of every returned allocation: (10) to ``EQ_TOL max(1, |U|_inf)`` [N, N m] ...
EQ_TOL = 1e-9
#: ... and every cone (2) and bound (12) to ``CONE_TOL`` [N].
CONE_TOL = 1e-9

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

#: Batches with at least this many wrenches run on all numba threads; smaller ones on one
#: (the dual: its one-thread kernel, so that a first run does not compile the parallel one).
#: Measured on the 2-core development machine (10,000 near-hover wrenches, s3q): one thread
#: 2.6-3.7 ms; two OpenMP threads 2.0 ms when the machine is idle but 12-16 ms when other
#: processes load it (a preempted worker stalls the parallel region), so a few-millisecond
#: batch gains little from threads and can lose a lot.
PARALLEL_MIN = 50_000

#: Decorators of every kernel (see the module docstring for the error model). ``jit_inline`` marks the
#: small helpers of the hot loops. They are no longer inlined by numba (``inline="always"`` copied
#: their IR into every call site, twice into the dual's row solve: 14 s of its 16 s first-run
#: compile); LLVM still inlines them where it pays, with the same results bit for bit.
jit_kernel = njit(cache=True, error_model="numpy")
jit_parallel = njit(cache=True, parallel=True, error_model="numpy")
jit_inline = njit(cache=True, error_model="numpy")


@jit_kernel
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


@jit_kernel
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


@jit_kernel
def lam_from_gamma(a: np.ndarray, Z: np.ndarray, gam: np.ndarray, L: np.ndarray) -> None:
    """``L = a + Z gam`` (all (3n,), Z (3n, k))."""
    N, k = Z.shape
    for r in range(N):
        v = a[r]
        for j in range(k):
            v += Z[r, j] * gam[j]
        L[r] = v


@jit_kernel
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


@jit_kernel
def finish_row(
    U: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    lbar: np.ndarray,
    phi: np.ndarray,
    d: np.ndarray,
    out: np.ndarray,
) -> bool:
    """Figures, cost and active flags of the allocation ``out[:3n]`` [N] of U; True iff it meets the tolerances.

    Writes the shared part of the row (layout in :mod:`smqtool.allocation.kernels.layout`):
    ``|L_i|`` [N], tilt_i (atan2 form) [rad], their uses, the violations ``[max |B L + U|,
    max (c_i|L_i| - p_i.L_i)+, max (|L_i| - lbar_i)+]``, the cost 1/2 |L|^2 [N^2], the active
    flags (a limit counts as active when its use exceeds 1 - 1e-6, a joint limit only for a
    quadrotor with thrust > 1e-9 N) and their number. Returns whether every entry is finite,
    (10) holds to ``EQ_TOL max(1, |U|_inf)`` and every cone and bound to ``CONE_TOL``: the
    check every kernel applies, in physical units, before it calls an answer OPTIMAL.
    """
    n = p.shape[0]
    o = thrust_at(n)
    f0, f1, f2 = U[0], U[1], U[2]
    t0, t1, t2 = U[3], U[4], U[5]
    cone = 0.0
    thr = 0.0
    cost = 0.0
    for i in range(n):
        x0, x1, x2 = out[3 * i], out[3 * i + 1], out[3 * i + 2]
        nx2 = x0 * x0 + x1 * x1 + x2 * x2
        cost += 0.5 * nx2
        nx = np.sqrt(nx2)
        pl = p[i, 0] * x0 + p[i, 1] * x1 + p[i, 2] * x2
        q0 = p[i, 1] * x2 - p[i, 2] * x1
        q1 = p[i, 2] * x0 - p[i, 0] * x2
        q2 = p[i, 0] * x1 - p[i, 1] * x0
        out[o + i] = nx
        tl = np.arctan2(np.sqrt(q0 * q0 + q1 * q1 + q2 * q2), pl) if nx > 0.0 else 0.0
        out[o + n + i] = tl
        out[o + 2 * n + i] = nx / lbar[i]
        out[o + 3 * n + i] = tl / phi[i]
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
    v = viol_at(n)
    out[v] = eq
    out[v + 1] = cone
    out[v + 2] = thr
    out[cost_at(n)] = cost
    fl = flags_at(n)
    na = 0
    for i in range(n):
        ft = 1.0 if out[o + 2 * n + i] > 1.0 - 1e-6 else 0.0
        fj = 1.0 if (out[o + 3 * n + i] > 1.0 - 1e-6 and out[o + i] > 1e-9) else 0.0
        out[fl + 2 * i] = ft
        out[fl + 2 * i + 1] = fj
        na += int(ft + fj)
    out[count_at(n)] = na
    umax = 1.0
    for a in range(6):
        umax = max(umax, abs(U[a]))
    # NaN compares False: a non-finite allocation fails here
    return eq <= EQ_TOL * umax and cone <= CONE_TOL and thr <= CONE_TOL and cost < np.inf


@jit_kernel
def clear_row(n: int, out: np.ndarray) -> None:
    """Zero the shared part of a row (no allocation) and set its cost to +inf."""
    for r in range(count_at(n) + 1):
        out[r] = 0.0
    out[cost_at(n)] = np.inf


@jit_inline
def beyond_thrust(U: np.ndarray, fmax: float, tmax: float) -> bool:
    """Whether U (6,) is certainly infeasible by size alone: ``|u_f|_inf > fmax`` or ``|u_tau|_inf > tmax``.

    ``fmax = sum_i lbar_i`` [N] bounds ``|sum_i L_i|`` and ``tmax = sum_i |d_i| lbar_i`` [N m]
    bounds ``|sum_i d_i x L_i|`` for every allocation (with 1e-9 relative slack, so points on
    the boundary are left to the solvers). Overflow-free for any finite U.
    """
    fu = max(abs(U[0]), abs(U[1]), abs(U[2]))
    tu = max(abs(U[3]), abs(U[4]), abs(U[5]))
    return fu > fmax * (1.0 + 1e-9) or tu > tmax * (1.0 + 1e-9)
