"""Closed-form S2Q allocation (Section V-C, Eqs. (44)-(45); NOTES.md Section 4).

For two quadrotors whose joint axes are perpendicular to the bar ``d_2 - d_1``,
work in a frame F_b whose first axis is ``e_b = (d_2 - d_1)/|d_2 - d_1|`` (rows
of ``R``: ``e_b``, then two unit vectors completing a right-handed frame).
With ``Sigma = -u_f`` (U = -B Lambda, Eq. (6)) and
``w = -u_tau + d_1 x u_f``, (10) reads ``Lambda_1 + Lambda_2 = Sigma`` and
``(d_2 - d_1) x Lambda_2 = w`` (the paper's (44) after moving the reference
point to x_1). In F_b, with ``l = |d_2 - d_1|``:

- ``w_b1 = 0`` is required: it is the unactuated component (rotation about the
  bar, Eq. (16)); a wrench with ``|w_b1| > RANGE_ATOL`` is infeasible;
- ``Lambda_2 = (sigma/2 - gamma, w_b3/l, -w_b2/l)`` and
  ``Lambda_1 = (sigma/2 + gamma, Sigma_b2 - w_b3/l, Sigma_b3 + w_b2/l)``,
  ``sigma = Sigma_b1``; only the along-bar split gamma is free and
  ``1/2|Lambda|^2 = gamma^2 + const`` (45).

With ``p_i`` perpendicular to the bar, ``p_i.Lambda_i`` does not depend on
gamma, and the cone (2) plus the bound (12) become ``|x_i| <= c_i`` with
``c_i = sqrt(min(a_i^2, b_i^2))``, ``a_i^2 = (p_i.Lambda_i)^2 / cos^2 phi_i - |Lambda_i,perp|^2``,
``b_i^2 = lambda_bar_i^2 - |Lambda_i,perp|^2`` (real only if ``p_i.Lambda_i >= 0``
and both are >= 0). The optimum is 0 clamped into
``[max(-c_1 - sigma/2, sigma/2 - c_2), min(c_1 - sigma/2, sigma/2 + c_2)]``;
the wrench is infeasible iff that interval is empty or some c_i is not real.

Differences to the paper
------------------------
- The clamp replaces the paper's three-case formula (same optimum, one line),
  and a_i uses the general axis p_i (the paper writes it for p_i = e_3). The
  printed cases are right for ``u_f1 >= 0`` (the situation of Fig. 5); for
  ``u_f1 < 0`` they must be mirrored (``gamma -> -gamma``): e.g. with
  ``c_1 >= c_2`` the optimum is ``u_f1/2 + c_2``, not ``u_f1/2 - c_2``. The
  clamp needs no case split (tests check both against each other).
- Signs follow U = -B Lambda (Eq. (6)): the paper's ``u_f1`` is ``-sigma`` here.
- The unactuated component is checked (the paper assumes u_u = 0).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation._nbcore import finish
from smqtool.allocation.result import AllocationResult
from smqtool.errors import SmqError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["PERPENDICULAR_TOL", "RANGE_ATOL", "ClosedFormAllocator", "closed_form_eligible"]

#: Joint axes count as perpendicular to the bar when |p_i . e_b| <= this.
PERPENDICULAR_TOL = 1e-9
#: A wrench is in range(B) when its unactuated component |w_b1| <= this [N m].
RANGE_ATOL = 1e-9

OPTIMAL, INFEASIBLE, OUT_OF_RANGE = 0, 1, 4
#: Output row: L (6) | thrust, tilt, thrust use, tilt use (4n) | violations (3) | cost | flags (2n) | count |
#: gamma (or infeasibility reason 1: empty interval, 2: c_i not real) | lo (or i) | hi (or a^2/b^2) | w_b1.
_W = 6 + 8 + 3 + 1 + 4 + 1 + 4


def closed_form_eligible(platform: Platform) -> str | None:
    """None if the closed form applies to ``platform``, else the reason it does not."""
    if platform.n != 2:
        return f"the closed form needs exactly two quadrotors ({platform.name} has {platform.n})"
    bar = platform.d[1] - platform.d[0]
    ln = float(np.linalg.norm(bar))
    if ln < 1e-9:
        return "the two attachment points coincide"
    e = bar / ln
    dots = np.abs(platform.p @ e)
    if np.any(dots > PERPENDICULAR_TOL):
        return f"the joint axes are not perpendicular to the bar (|p_i.e_bar| = {dots.max():.2e})"
    return None


def _bar_frame(platform: Platform) -> FloatArray:
    """R, shape (3, 3): rows e_b = (d2-d1)/|d2-d1|, then e_3b x e_b, e_3b (right-handed)."""
    e1 = platform.d[1] - platform.d[0]
    e1 = e1 / np.linalg.norm(e1)
    e3 = platform.p[0] - (platform.p[0] @ e1) * e1
    e3 = e3 / np.linalg.norm(e3)
    e2 = np.cross(e3, e1)
    return np.array([e1, e2, e3])


@njit(cache=True)
def _cf_one(U: np.ndarray, geo: np.ndarray, lim: np.ndarray, ell: float, out: np.ndarray) -> int:
    """Closed-form allocation of one wrench U (6,) [N, N m]; returns the status.

    ``geo`` (9, 3) stacks R (3 rows), d (2), p (2) and p in F_b (2); ``lim`` (4, 2)
    stacks cos phi_i, cos^2 phi_i, lambda_bar_i [N], phi_i [rad]; ``ell`` = |d_2 - d_1| [m];
    ``out`` (_W,) receives the output row.
    """
    R = geo[0:3]
    d = geo[3:5]
    p = geo[5:7]
    pb = geo[7:9]
    c = lim[0]
    c2 = lim[1]
    lbar = lim[2]
    phi = lim[3]
    for r in range(out.shape[0]):
        out[r] = 0.0
    uf0, uf1, uf2 = U[0], U[1], U[2]
    # Sigma = -u_f ; w = -u_tau + d1 x u_f
    S = (-uf0, -uf1, -uf2)
    w = (
        -U[3] + d[0, 1] * uf2 - d[0, 2] * uf1,
        -U[4] + d[0, 2] * uf0 - d[0, 0] * uf2,
        -U[5] + d[0, 0] * uf1 - d[0, 1] * uf0,
    )
    Sb = np.empty(3)
    wb = np.empty(3)
    for r in range(3):
        Sb[r] = R[r, 0] * S[0] + R[r, 1] * S[1] + R[r, 2] * S[2]
        wb[r] = R[r, 0] * w[0] + R[r, 1] * w[1] + R[r, 2] * w[2]
    out[_W - 1] = wb[0]
    if abs(wb[0]) > RANGE_ATOL:
        out[6 + 8 + 3] = np.inf
        return OUT_OF_RANGE
    y = (Sb[1] - wb[2] / ell, wb[2] / ell)
    z = (Sb[2] + wb[1] / ell, -wb[1] / ell)
    sig = Sb[0]
    ci = np.empty(2)
    for i in range(2):
        pl = pb[i, 1] * y[i] + pb[i, 2] * z[i]
        perp2 = y[i] * y[i] + z[i] * z[i]
        a2 = pl * pl / c2[i] - perp2
        b2 = lbar[i] * lbar[i] - perp2
        m2 = min(a2, b2)
        if pl < 0.0 or m2 < 0.0:
            out[6 + 8 + 3] = np.inf
            out[_W - 4] = 2.0
            out[_W - 3] = i
            out[_W - 2] = m2 if pl >= 0.0 else -np.inf
            return INFEASIBLE
        ci[i] = np.sqrt(m2)
    lo = max(-ci[0] - 0.5 * sig, 0.5 * sig - ci[1])
    hi = min(ci[0] - 0.5 * sig, 0.5 * sig + ci[1])
    out[_W - 3] = lo
    out[_W - 2] = hi
    if lo > hi:
        out[6 + 8 + 3] = np.inf
        out[_W - 4] = 1.0
        return INFEASIBLE
    g = min(max(0.0, lo), hi)
    out[_W - 4] = g
    xb = (0.5 * sig + g, 0.5 * sig - g)
    for i in range(2):
        for r in range(3):
            out[3 * i + r] = R[0, r] * xb[i] + R[1, r] * y[i] + R[2, r] * z[i]
    L = out[:6]
    o = 6
    out[o + 11] = finish(U, L, p, c, lbar, phi, d, out[o : o + 11])
    na = 0
    for i in range(2):
        ft = 1.0 if out[o + 4 + i] > 1.0 - 1e-6 else 0.0
        fj = 1.0 if (out[o + 6 + i] > 1.0 - 1e-6 and out[o + i] > 1e-9) else 0.0
        out[o + 12 + 2 * i] = ft
        out[o + 13 + 2 * i] = fj
        na += int(ft + fj)
    out[o + 16] = na
    return OPTIMAL


@njit(cache=True, parallel=True)
def _cf_many(W: np.ndarray, geo: np.ndarray, lim: np.ndarray, ell: float, outs: np.ndarray, status: np.ndarray) -> None:
    """:func:`_cf_one` over the rows of W (m, 6) in parallel."""
    for i in prange(W.shape[0]):
        status[i] = _cf_one(W[i], geo, lim, ell, outs[i])


class ClosedFormAllocator:
    """Closed-form S2Q allocation (Section V-C), exact up to round-off.

    Parameters
    ----------
    platform : Platform
        Two quadrotors, joint axes perpendicular to the bar.

    Raises
    ------
    SmqError
        When the design is not eligible (see :func:`closed_form_eligible`).
    """

    name = "closed-form"

    def __init__(self, platform: Platform) -> None:
        why = closed_form_eligible(platform)
        if why is not None:
            raise SmqError(f"closed-form solver not applicable to {platform.name}: {why}")
        self.platform = platform
        self.R = _bar_frame(platform)
        c = np.cos(platform.joint_range)
        self._geo = np.ascontiguousarray(np.vstack([self.R, platform.d, platform.p, platform.p @ self.R.T]))
        self._lim = np.ascontiguousarray(np.vstack([c, c**2, platform.max_thrust, platform.joint_range]))
        self._ell = float(np.linalg.norm(platform.d[1] - platform.d[0]))
        self._names = [q.name for q in platform.quadrotors]

    def solve(self, U: ArrayLike, warm_start: ArrayLike | None = None) -> AllocationResult:
        """Allocate one wrench U, shape (6,), F_O at x_c [N, N m] (``warm_start`` is ignored)."""
        Uv = np.array(U, dtype=float).reshape(6)
        if not math.isfinite(sum(Uv.tolist())):  # NaN or inf anywhere (cheaper than np.isfinite here)
            raise SmqError(f"wrench contains NaN or infinite values: {Uv.tolist()}")
        out = np.empty(_W)
        st = _cf_one(Uv, self._geo, self._lim, self._ell, out)
        if st == OUT_OF_RANGE:
            status = (
                f"infeasible: U has an unactuated component (rotation about the bar) of {out[_W - 1]:.3g} N m"
                f" (tolerance {RANGE_ATOL:g})"
            )
            return AllocationResult.build(self.platform, Uv, None, self.name, status, 0)
        if st == INFEASIBLE:
            if out[_W - 4] == 1.0:
                lo, hi = out[_W - 3], out[_W - 2]
                status = f"infeasible (closed form: the interval for gamma, [{lo:.4g}, {hi:.4g}] N, is empty)"
            else:
                i = int(out[_W - 3])
                status = (
                    f"infeasible (closed form: c_{i + 1} is not real; {self._names[i]}'s across-bar thrust alone"
                    " breaks its joint range or thrust bound)"
                )
            return AllocationResult.build(self.platform, Uv, None, self.name, status, 0)
        o = 6
        active: list[str] = []
        if out[o + 16] > 0:
            for i in range(2):
                if out[o + 12 + 2 * i]:
                    active.append(f"{self._names[i]}:thrust")
                if out[o + 13 + 2 * i]:
                    active.append(f"{self._names[i]}:joint")
        return AllocationResult._trusted(
            U=Uv,
            feasible=True,
            solver=self.name,
            status="optimal (closed form)",
            iterations=0,
            cost=float(out[o + 11]),
            thrust=out[o : o + 2],
            tilt=out[o + 2 : o + 4],
            thrust_use=out[o + 4 : o + 6],
            tilt_use=out[o + 6 : o + 8],
            active=tuple(active),
            violation=out[o + 8 : o + 11],
            _Lambda=out[:6].reshape(2, 3),
        )

    def solve_batch(self, W: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, int]:
        """Allocate the rows of W (m, 6) [N, N m] in parallel.

        Returns feasible (m,), Lambda (m, 2, 3) [N], cost (m,) [N^2], tilt (m, 2) [rad],
        thrust_use (m, 2) and 0 (no hand-overs); infeasible rows are zeros (cost +inf).
        """
        m = W.shape[0]
        outs = np.empty((m, _W))
        status = np.empty(m, dtype=np.int64)
        _cf_many(W, self._geo, self._lim, self._ell, outs, status)
        feas = status == OPTIMAL
        return feas, outs[:, :6].reshape(m, 2, 3), outs[:, 17], outs[:, 8:10], outs[:, 10:12], 0
