"""Closed-form S2Q allocation (Section V-C, Eqs. (44)-(45); ``docs/conventions.md`` Section 4).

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
- Wrenches beyond any possible thrust (``|u_f| > lambda_bar_1 + lambda_bar_2``
  or ``|u_tau| > sum |d_i| lambda_bar_i``) are infeasible before any square is
  formed (no overflow), and every answer is checked in physical units (EQ_TOL,
  CONE_TOL); one that misses them goes to the SOCP (compiled kernel:
  :mod:`smqtool.allocation.kernels.closed_form`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.compiled import CompiledAllocator
from smqtool.allocation.kernels import closed_form as K
from smqtool.allocation.kernels import core
from smqtool.allocation.kernels.layout import CF_EXTRA
from smqtool.allocation.kernels.record import AllocatorData, closed_form_data
from smqtool.allocation.result import AllocationResult
from smqtool.errors import ArgumentError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["PERPENDICULAR_TOL", "RANGE_ATOL", "ClosedFormAllocator", "closed_form_eligible"]

#: Joint axes count as perpendicular to the bar when |p_i . e_b| <= this.
PERPENDICULAR_TOL = 1e-9
#: A wrench is in range(B) when its unactuated component |w_b1| <= this [N m].
RANGE_ATOL = 1e-9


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


class ClosedFormAllocator(CompiledAllocator):
    """Closed-form S2Q allocation (Section V-C), exact up to round-off.

    Parameters
    ----------
    platform : Platform
        Two quadrotors, joint axes perpendicular to the bar.

    Raises
    ------
    ArgumentError
        When the design is not eligible (see :func:`closed_form_eligible`).
    """

    name = "closed-form"

    def __init__(self, platform: Platform) -> None:
        why = closed_form_eligible(platform)
        if why is not None:
            raise ArgumentError("solver", f"closed-form solver not applicable to {platform.name}: {why}")
        super().__init__(platform, CF_EXTRA)
        self.R = _bar_frame(platform)
        c = np.cos(platform.joint_range)
        tol_row = [RANGE_ATOL, self.fmax, self.tmax]
        self._geo = np.ascontiguousarray(np.vstack([self.R, platform.d, platform.p, platform.p @ self.R.T, tol_row]))
        self._lim = np.ascontiguousarray(np.vstack([c, c**2, platform.max_thrust, platform.joint_range]))
        self._ell = float(np.linalg.norm(platform.d[1] - platform.d[0]))

    def solve(self, U: ArrayLike, warm_start: ArrayLike | None = None) -> AllocationResult:
        """Allocate one wrench U, shape (6,), F_O at x_c [N, N m] (``warm_start`` is ignored).

        Raises
        ------
        ArgumentError
            Wrong shape, NaN or infinite entries.
        """
        return super().solve(U)

    def kernel_data(self) -> AllocatorData:
        """The record of the closed form's kernel in the compiled closed loop."""
        return closed_form_data(self.n, self._geo, self._lim, self._ell, self._width)

    def _run_one(self, Uv: FloatArray, out: FloatArray) -> int:
        return K.cf_one(Uv, self._geo, self._lim, self._ell, out)

    def _run_many(self, W: FloatArray, outs: FloatArray, status: NDArray[np.int64]) -> None:
        K.cf_many(W, self._geo, self._lim, self._ell, outs, status)

    def _optimal_reason(self, tail: Sequence[float]) -> tuple[str, int]:
        return "closed form", 0

    def _infeasible_reason(self, Uv: FloatArray, st: int, out: FloatArray) -> tuple[str, int]:
        e = self._lay.extra
        if st == core.OUT_OF_RANGE:
            return (
                f"U has an unactuated component (rotation about the bar) of {out[e + 3]:.3g} N m"
                f" (tolerance {RANGE_ATOL:g})"
            ), 0
        if out[e] == 1.0:
            return f"closed form: the interval for gamma, [{out[e + 1]:.4g}, {out[e + 2]:.4g}] N, is empty", 0
        i = int(out[e + 1])
        return (
            f"closed form: c_{i + 1} is not real; {self._names[i]}'s across-bar thrust alone"
            " breaks its joint range or thrust bound"
        ), 0
