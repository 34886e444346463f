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

import types
from typing import Any, Literal

import numba as nb
import numpy as np

from smqtool.allocation.kernels.closed_form import cf_one
from smqtool.allocation.kernels.dual import dual_one
from smqtool.control._s2q_kernel import s2q_control
from smqtool.control._se3_kernel import se3_control
from smqtool.geometry._nb import copy_mat, copy_vec
from smqtool.simulation._sensor_kernel import measure
from smqtool.simulation._step_kernel import ALLOC_CLOSED_FORM, ALLOC_DUAL, ALLOC_PYTHON, NOT_FINITE

__all__ = ["LAW_S2Q", "LAW_SE3", "STEPS", "specialise", "step_index"]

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
            copy_vec(mx, x)
            copy_mat(mR, R)
            copy_vec(mv, v)
            copy_vec(mw, w)
        at = measure(hist, j, noise, normals, at, mx, mR, mv, mw)
        _, d_e, mbar, J, g, kx, kr, kv, eta, mats = ctrl
        rx, rv, ra, rR, rw, rwd, rF = ref
        xi = np.empty(6)
        for a in range(3):
            xi[a], xi[3 + a] = mv[a], mw[a]
        if law == LAW_SE3:
            Uc, V, diss = se3_control(mx, mR, xi, rx[k], rv[k], ra[k], rR[k], rw[k], rwd[k], d_e, mbar, J, g, kx,
                                      kr, kv, eta, rF[k])  # fmt: skip
        else:
            Uc, V, diss = s2q_control(mx, mR, xi, rx[k], rv[k], ra[k], rR[k], rw[k], rwd[k], d_e, mbar, J, g, kx,
                                      kr, kv, mats, rF[k])  # fmt: skip
        copy_vec(U, Uc)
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


def specialise(fn: Any, name: str, inline: Literal["never", "always"] = "never", **names: Any) -> Any:
    """``nb.njit(cache=True)`` of a copy of the plain function fn named ``name``, with global names replaced.

    numba freezes global values into the code (dispatchers are called directly, constants
    prune their branches). The variant's own name gives it its own cache file: numba keys a
    function's on-disk cache by its source, qualified name and signature, not by its globals.
    ``inline="always"``: numba inlines the variant into its caller instead of compiling it on
    its own (one compilation less, and the caller does not re-link its code).
    """
    f = types.FunctionType(fn.__code__, {**fn.__globals__, **names}, name, fn.__defaults__, fn.__closure__)
    f.__qualname__, f.__doc__ = name, fn.__doc__
    return nb.njit(cache=True, inline=inline)(f)
