"""One compiled (numba) control step of the closed loop: measure, control, allocate (fast path).

Shared by every plant's compiled loop (:mod:`smqtool.simulation._loop_kernel` for
``rigid`` / ``quadrotors``, :mod:`smqtool.simulation._mujoco_loop_kernel` for
``mujoco``). The pieces are the same kernels the Python objects run:

* the sensor of :mod:`smqtool.simulation._sensor_kernel` (delay, noise);
* the SE(3) law (20) (:func:`smqtool.control._se3_kernel.se3_control`) or the S2Q
  law (37) (:func:`smqtool.control._s2q_kernel.s2q_control`);
* the allocator's own kernel: the dual (:func:`smqtool.allocation.kernels.dual.dual_one`,
  cold start, as ``DualAllocator.solve``) or the S2Q closed form
  (:func:`smqtool.allocation.kernels.closed_form.cf_one`).

The step hands its result back as the allocator's status code. Only OPTIMAL is
final here; every other status (infeasible, a hand-over to the SOCP, a
non-finite command, or an allocator without a kernel: ``barrier``, ``socp``)
goes back to Python, which calls the allocator's ``solve`` for that wrench and
applies the infeasibility policy exactly as the reference loop does.

Tuples (all arrays contiguous float64 unless noted)
---------------------------------------------------
ctrl
    ``(kind, d_e (3,), mbar, Jbar (3, 3), g, k_x, k_r, k_v, eta (3,), mats)``: kind 0 = SE(3),
    1 = S2Q; mats the S2Q matrices (:meth:`~smqtool.control.s2q.S2QController.packed`; dummies for SE(3)).
ref
    ``(x, v, a (m, 3), R (m, 3, 3), w, w_dot (m, 3), F_e (m, 6))``: the sampled reference and the
    feed-forward wrench (zeros when there is none), F_W / F_D / F_O as in ``Reference``.
alloc
    ``(kind, D, n, tol, cert_tol, warm, geo, lim, ell)``: kind 0 = no kernel (Python), 1 = dual
    (D packed data; ``warm`` False: cold starts, as ``DualAllocator.solve``; a run-time flag, not a
    constant here, so that numba compiles the dual's kernel once, for ``bool``), 2 = closed form
    (geo, lim, ell).
meas
    ``(x (3,), R (3, 3), v (3,), w (3,))``: work arrays for the measured state.
"""

from __future__ import annotations

from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.kernels.closed_form import cf_one
from smqtool.allocation.kernels.core import OPTIMAL
from smqtool.allocation.kernels.dual import dual_one
from smqtool.allocation.kernels.layout import count_at, flags_at
from smqtool.control._s2q_kernel import s2q_control
from smqtool.control._se3_kernel import se3_control
from smqtool.geometry._nb import copy_mat, copy_vec
from smqtool.simulation._sensor_kernel import measure

FloatArray = NDArray[np.float64]

__all__ = ["ALLOC_CLOSED_FORM", "ALLOC_DUAL", "ALLOC_PYTHON", "NOT_FINITE", "OPTIMAL", "control_step", "row_saturated"]

#: ``alloc`` kinds.
ALLOC_PYTHON, ALLOC_DUAL, ALLOC_CLOSED_FORM = 0, 1, 2
#: Status of a step whose command is not finite or whose allocator has no kernel (Python decides).
NOT_FINITE = -1


@nb.njit(cache=True)
def row_lambda(row: FloatArray, Lam: FloatArray) -> None:
    """Copy the thrust vectors of an allocation row (its first 3n entries) into ``Lam``, shape (n, 3), F_O [N].

    A loop rather than ``Lam[:, :] = row[:3 * n].reshape(n, 3)``, which makes numba compile its
    broadcasting setitem (see :func:`smqtool.geometry._nb.copy_vec`).
    """
    for i in range(Lam.shape[0]):
        for a in range(3):
            Lam[i, a] = row[3 * i + a]


@nb.njit(cache=True)
def row_saturated(row: FloatArray, n: int) -> bool:
    """Whether an OPTIMAL allocation row has an active limit (``bool(AllocationResult.active)``)."""
    if row[count_at(n)] == 0.0:
        return False
    f = flags_at(n)
    for i in range(2 * n):
        if row[f + i] != 0.0:
            return True
    return False


@nb.njit(cache=True)
def control_step(
    k: int,
    j: int,
    true_state: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    hist: FloatArray,
    noise: FloatArray,
    normals: FloatArray,
    at: int,
    ctrl: Any,
    ref: Any,
    alloc: Any,
    meas: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    U: FloatArray,
    row: FloatArray,
) -> tuple[int, int, float, float]:
    """Control step k after j integration steps: ``(status, next normal, V [J], k_v |e|^2 [W])``.

    ``true_state`` is the plant's (x, R, v, w) now (the measurement without delay); U (6,) receives
    the command, F_O at x_c [N, N m]; ``row`` the allocation row (``Lambda`` in its first 3n entries)
    when status is OPTIMAL. Tuples: module docstring.
    """
    mx, mR, mv, mw = meas
    if hist.shape[0] == 1:
        x, R, v, w = true_state
        copy_vec(mx, x)
        copy_mat(mR, R)
        copy_vec(mv, v)
        copy_vec(mw, w)
    at = measure(hist, j, noise, normals, at, mx, mR, mv, mw)
    kind, d_e, mbar, J, g, kx, kr, kv, eta, mats = ctrl
    rx, rv, ra, rR, rw, rwd, rF = ref
    xi = np.empty(6)
    for a in range(3):
        xi[a], xi[3 + a] = mv[a], mw[a]
    if kind == 0:
        Uc, V, diss = se3_control(mx, mR, xi, rx[k], rv[k], ra[k], rR[k], rw[k], rwd[k], d_e, mbar, J, g, kx, kr, kv,
                                  eta, rF[k])  # fmt: skip
    else:
        Uc, V, diss = s2q_control(mx, mR, xi, rx[k], rv[k], ra[k], rR[k], rw[k], rwd[k], d_e, mbar, J, g, kx, kr, kv,
                                  mats, rF[k])  # fmt: skip
    copy_vec(U, Uc)
    akind, D, n, tol, cert_tol, warm, geo, lim, ell = alloc
    if akind == ALLOC_PYTHON or not np.all(np.isfinite(Uc)):
        return NOT_FINITE, at, V, diss
    if akind == ALLOC_DUAL:
        st = dual_one(U, D, n, tol, cert_tol, warm, row)
    else:
        st = cf_one(U, geo, lim, ell, row)
    return st, at, V, diss
