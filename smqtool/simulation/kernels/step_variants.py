"""The control step of the compiled loops, specialised by controller and allocator kind.

One control step: measure (the sensor of :mod:`smqtool.simulation.kernels.sensor`: delay,
noise), control (the SE(3) law (20), :func:`smqtool.control._se3_kernel.se3_control`, or the S2Q
law (37), :func:`smqtool.control._s2q_kernel.s2q_control`) and allocate with the allocator's own
kernel (the dual, :func:`smqtool.allocation.kernels.dual.dual_one`, cold start as
``DualAllocator.solve``; or the S2Q closed form, :func:`smqtool.allocation.kernels.closed_form.cf_one`).
Shared by every plant's compiled loop (:mod:`smqtool.simulation.kernels.loop` for ``rigid`` /
``quadrotors``, :mod:`smqtool.simulation.kernels.mujoco_step` for ``mujoco``).

The step hands its result back as the allocator's status code. Only OPTIMAL is final; every
other status (infeasible, a hand-over to the SOCP, a non-finite command, or an allocator without
a kernel: ``barrier``, ``socp``) goes back to Python, which calls the allocator's ``solve`` for
that wrench and applies the infeasibility policy exactly as the reference loop does.

:data:`STEPS` holds one step per (law, allocator) pair, made by :func:`_make_step` (the one
template) with the kinds as compile-time constants: numba prunes the other branches, and a run
compiles only its own law and allocator. The kinds are closure constants (plain ints: numba
keys a closure's cache entry by its cell contents, so each variant is cached apart). The steps
are inlined (``inline="always"``) into the loop that calls them: numba does not compile them on
their own, so their code is compiled and linked once, in the loop.

Records: ``sensor`` :class:`~smqtool.simulation.kernels.records.SensorData`, ``ctrl``
:class:`~smqtool.control.records.ControllerData`, ``ref``
:class:`~smqtool.simulation.kernels.records.ReferenceData`, ``alloc``
:class:`~smqtool.allocation.kernels.record.AllocatorData`, ``meas``
:class:`~smqtool.simulation.kernels.records.MeasWork`.
"""

from __future__ import annotations

import types
from typing import Any, Literal

import numba as nb
import numpy as np

from smqtool.allocation.kernels.closed_form import cf_one
from smqtool.allocation.kernels.dual import dual_one
from smqtool.allocation.kernels.record import ALLOC_CLOSED_FORM, ALLOC_DUAL, ALLOC_PYTHON
from smqtool.control._s2q_kernel import s2q_control
from smqtool.control._se3_kernel import se3_control
from smqtool.control.records import LAW_S2Q, LAW_SE3
from smqtool.geometry._nb import copy_mat, copy_vec
from smqtool.simulation.kernels.sensor import measure
from smqtool.simulation.kernels.step import NOT_FINITE

__all__ = ["LAW_S2Q", "LAW_SE3", "STEPS", "specialise", "step_index"]

_ALLOCS = (ALLOC_PYTHON, ALLOC_DUAL, ALLOC_CLOSED_FORM)


def step_index(law: int, alloc: int) -> int:
    """Index in :data:`STEPS` of the step for control-law kind ``law`` and allocator kind ``alloc``."""
    return len(_ALLOCS) * law + _ALLOCS.index(alloc)


def _make_step(law: int, akind: int) -> Any:
    """The control step for one (law, allocator) kind pair (module docstring)."""

    @nb.njit(cache=True, inline="always")
    def step(k, j, true_state, sensor, at, ctrl, ref, alloc, meas, U, row):
        """Control step k after j integration steps: ``(status, next normal, V [J], k_v |e|^2 [W])``.

        ``true_state`` is the plant's (x, R, v, w) now (the measurement without delay); ``at`` the
        next unread normal of ``sensor``; U (6,) receives the command, F_O at x_c [N, N m]; ``row``
        the allocation row (``Lambda`` in its first 3n entries) when status is OPTIMAL.
        """
        mx, mR, mv, mw = meas.x, meas.R, meas.v, meas.w
        hist = sensor.hist
        if hist.shape[0] == 1:
            x, R, v, w = true_state
            copy_vec(mx, x)
            copy_mat(mR, R)
            copy_vec(mv, v)
            copy_vec(mw, w)
        at = measure(hist, j, sensor.noise, sensor.normals, at, mx, mR, mv, mw)
        c = ctrl
        xi = np.empty(6)
        for a in range(3):
            xi[a], xi[3 + a] = mv[a], mw[a]
        if law == LAW_SE3:
            Uc, V, diss = se3_control(mx, mR, xi, ref.x[k], ref.v[k], ref.a[k], ref.R[k], ref.w[k], ref.w_dot[k],
                                      c, ref.F_e[k])  # fmt: skip
        else:
            Uc, V, diss = s2q_control(mx, mR, xi, ref.x[k], ref.v[k], ref.a[k], ref.R[k], ref.w[k], ref.w_dot[k],
                                      c, ref.F_e[k])  # fmt: skip
        copy_vec(U, Uc)
        if akind == ALLOC_PYTHON:
            return NOT_FINITE, at, V, diss
        if not np.all(np.isfinite(Uc)):
            return NOT_FINITE, at, V, diss
        if akind == ALLOC_DUAL:
            st = dual_one(U, alloc.D, alloc.n, alloc.tol, alloc.cert_tol, alloc.warm, row)
        else:
            st = cf_one(U, alloc.geo, alloc.lim, alloc.ell, row)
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
