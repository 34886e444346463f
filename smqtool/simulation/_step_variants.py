"""The control step of :mod:`smqtool.simulation._step_kernel`, specialised by controller and allocator kind.

:func:`~smqtool.simulation._step_kernel.control_step` branches on the run-time kinds in its
``ctrl`` and ``alloc`` tuples, so numba compiles (and links into every caller) both control
laws and both allocator kernels. :data:`STEPS` holds one step per (law, allocator) pair whose
kinds are compile-time constants: numba prunes the other branches, and a run compiles only
its own law (Eq. (20) or (37)) and allocator. Same arguments, same operations in the same
order and the same result as ``control_step`` (tuples: its module docstring).

The kinds are closure constants (plain ints: numba keys a closure's cache entry by its cell
contents, so each variant is cached apart). The steps are inlined (``inline="always"``) into
the loop that calls them: numba does not compile them on their own, so their code is
compiled and linked once, in the loop.
"""

from __future__ import annotations

from typing import Any

import numba as nb
import numpy as np

from smqtool.allocation.kernels.closed_form import cf_one
from smqtool.allocation.kernels.dual import dual_one
from smqtool.control._s2q_kernel import s2q_control
from smqtool.control._se3_kernel import se3_control
from smqtool.simulation._sensor_kernel import measure
from smqtool.simulation._step_kernel import ALLOC_CLOSED_FORM, ALLOC_DUAL, ALLOC_PYTHON, NOT_FINITE

__all__ = ["LAW_S2Q", "LAW_SE3", "STEPS", "step_index"]

#: Control-law kinds (``ctrl[0]``).
LAW_SE3, LAW_S2Q = 0, 1
_ALLOCS = (ALLOC_PYTHON, ALLOC_DUAL, ALLOC_CLOSED_FORM)


def step_index(law: int, alloc: int) -> int:
    """Index in :data:`STEPS` of the step for control-law kind ``law`` and allocator kind ``alloc``."""
    return len(_ALLOCS) * law + _ALLOCS.index(alloc)


def _make_step(law: int, akind: int) -> Any:
    """The control step for one (law, allocator) kind pair (module docstring)."""

    @nb.njit(cache=True, inline="always")
    def step(k, j, true_state, hist, noise, normals, at, ctrl, ref, alloc, meas, U, row):
        """:func:`~smqtool.simulation._step_kernel.control_step` for this law and allocator kind."""
        mx, mR, mv, mw = meas
        if hist.shape[0] == 1:
            x, R, v, w = true_state
            mx[:] = x
            mR[:, :] = R
            mv[:] = v
            mw[:] = w
        at = measure(hist, j, noise, normals, at, mx, mR, mv, mw)
        _, d_e, mbar, J, g, kx, kr, kv, eta, mats = ctrl
        rx, rv, ra, rR, rw, rwd, rF = ref
        xi = np.empty(6)
        xi[:3] = mv
        xi[3:] = mw
        if law == LAW_SE3:
            Uc, V, diss = se3_control(mx, mR, xi, rx[k], rv[k], ra[k], rR[k], rw[k], rwd[k], d_e, mbar, J, g, kx,
                                      kr, kv, eta, rF[k])  # fmt: skip
        else:
            Uc, V, diss = s2q_control(mx, mR, xi, rx[k], rv[k], ra[k], rR[k], rw[k], rwd[k], d_e, mbar, J, g, kx,
                                      kr, kv, mats, rF[k])  # fmt: skip
        U[:] = Uc
        _, D, n, tol, cert_tol, warm, geo, lim, ell = alloc
        if akind == ALLOC_PYTHON:
            return NOT_FINITE, at, V, diss
        if not np.all(np.isfinite(Uc)):
            return NOT_FINITE, at, V, diss
        if akind == ALLOC_DUAL:
            st = dual_one(U, D, n, tol, cert_tol, warm, row)
        else:
            st = cf_one(U, geo, lim, ell, row)
        return st, at, V, diss

    return step


#: The steps, indexed by :func:`step_index`; numba compiles each on its first call.
STEPS = tuple(_make_step(law, a) for law in (LAW_SE3, LAW_S2Q) for a in _ALLOCS)
