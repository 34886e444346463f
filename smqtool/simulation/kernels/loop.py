"""The compiled (numba) closed loop of the ``rigid`` and ``quadrotors`` plants.

:func:`loop_for` gives the loop of a run: it runs control steps (the run's step of
:mod:`smqtool.simulation.kernels.step_variants`: :func:`~smqtool.simulation.kernels.step.control_step`
specialised by controller and allocator kind), logging, the divergence check and the plant's
integration steps (zero-order hold, the external wrench of :mod:`smqtool.simulation.kernels.environment`,
the quadrotor bank of :mod:`smqtool.simulation.kernels.quadrotors`, RKMK4 of
:mod:`smqtool.simulation.kernels.rigid`, the delay buffer) until something needs Python, and says what
(:mod:`smqtool.simulation.loop.compiled` drives it). The maths is the readable
reference loop's (``smqtool.simulation.loop.python_loop``), step for step.

Compile cost: numba compiles a kernel together with everything it calls (and links the
callees' code into it), so the loop exists in one variant per (control law, allocator,
plant) kind triple, with the kinds as compile-time constants: a run compiles only its own
law, allocator kernel and plant (not the S2Q law, the closed form or the quadrotor bank
of an S3Q run on the rigid plant). The variants are copies of the plain templates
:func:`_run_loop` and :func:`_integrate_steps` with their own globals and names
(:func:`~smqtool.simulation.kernels.step_variants.specialise`), so each one caches on disk in its own file.

Records (:mod:`smqtool.simulation.kernels.records`; arrays are updated in place)
-------------------------------------------------------------------------------
``plant`` :class:`~smqtool.simulation.plants.base.PlantData`,
``bank`` :class:`~smqtool.simulation.plants.base.BankData`,
``env`` :class:`~smqtool.simulation.kernels.environment.EnvData`, ``sensor``
:class:`~smqtool.simulation.kernels.records.SensorData`, ``ctrl``
:class:`~smqtool.control.records.ControllerData`, ``ref``
:class:`~smqtool.simulation.kernels.records.ReferenceData`, ``alloc``
:class:`~smqtool.allocation.kernels.record.AllocatorData`, ``log``
:class:`~smqtool.simulation.kernels.records.LogData`, ``work``
:class:`~smqtool.simulation.kernels.records.LoopWork`, ``limits``
:class:`~smqtool.simulation.kernels.records.Limits`.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numba as nb
import numpy as np

from smqtool.geometry._nb import copy_mat, copy_vec
from smqtool.simulation.kernels.environment import env_wrench
from smqtool.simulation.kernels.quadrotors import quad_bank_step
from smqtool.simulation.kernels.rigid import rigid_step
from smqtool.simulation.kernels.sensor import push_state
from smqtool.simulation.kernels.step import OPTIMAL, row_lambda, row_saturated
from smqtool.simulation.kernels.step_variants import STEPS, specialise, step_index

__all__ = ["DIVERGED", "DONE", "NEED_ALLOCATION", "NEED_NORMALS", "PAUSE", "loop_for"]

#: What a loop returns for (status, k).
DONE, DIVERGED, NEED_ALLOCATION, NEED_NORMALS, PAUSE = 0, 1, 2, 3, 4


@nb.njit(cache=True)
def _thrust_vectors(Rq: np.ndarray, thrust: np.ndarray, R: np.ndarray, out: np.ndarray) -> None:
    """The bank's actual thrust vectors lambda_i R_o^T R_i e3 into out (n, 3), F_O [N], from the quadrotors'
    attitudes Rq (n, 3, 3) and thrusts (n,) [N]."""
    for i in range(Rq.shape[0]):
        for a in range(3):
            out[i, a] = thrust[i] * (R[0, a] * Rq[i, 0, 2] + R[1, a] * Rq[i, 1, 2] + R[2, a] * Rq[i, 2, 2])


@nb.njit(cache=True)
def _applied(B: np.ndarray, L: np.ndarray) -> np.ndarray:
    """U = -B Lambda (Eq. (6)), (6,), F_O at x_c [N, N m], for thrust vectors L (n, 3) [N].

    The product is numpy's (the same BLAS call as the reference plant), so that the two loops
    round alike: the nearest-feasible projection and the joint stops amplify any difference.
    """
    return -(B @ L.reshape(-1))


@nb.njit(cache=True)
def _diverged(xe: np.ndarray, xd: np.ndarray, R: np.ndarray, Rd: np.ndarray, pos2: float, cos_lim: float) -> bool:
    """Non-finite or |x_e - x_d|^2 > pos2 [m^2], or tr(R_d^T R) < 1 + 2 cos_lim."""
    e = xe - xd
    if not np.all(np.isfinite(e)):
        return True
    tr = 0.0
    for a in range(3):
        for b in range(3):
            tr += Rd[a, b] * R[a, b]
    return e[0] * e[0] + e[1] * e[1] + e[2] * e[2] > pos2 or tr < 1.0 + 2.0 * cos_lim


def _integrate_steps(k: int, plant: Any, bank: Any, env: Any, sensor: Any, Lam: np.ndarray, Fe: np.ndarray) -> None:
    """The plant's ``sub`` integration steps after control step k with Lam (n, 3) [N] held (template)."""
    x, R, v, w, h, sub, m, J, Jinv, g, B, t = plant.x, plant.R, plant.v, plant.w, plant.h, plant.sub, plant.m, \
        plant.J, plant.Jinv, plant.g, plant.B, plant.t  # fmt: skip
    # read the records once (each attribute read of an array counts a reference; not per step)
    Rq, wq, thrust, Jq, Jqinv, lbar, p, phi = bank.R, bank.w, bank.thrust, bank.J, bank.Jinv, bank.lambda_bar, \
        bank.p, bank.phi  # fmt: skip
    wn, zeta, lag, stops, sat = bank.bandwidth, bank.damping, bank.lag, bank.stops, bank.sat
    events, par, dist = env.events, env.par, env.dist
    hist, normals, cursor = sensor.hist, sensor.normals, sensor.cursor
    z3 = np.zeros(3)
    f, tau = z3, z3
    U = _applied(B, Lam)
    thr = np.empty_like(Lam)
    xs, Rs, vs, ws = x.copy(), R.copy(), v.copy(), w.copy()
    for jj in range(sub):
        if par.active:
            cursor[0] = env_wrench(t[k] + jj * h, Rs, ws, events, par, dist, normals, cursor[0], Fe)
            f, tau = Fe[:3].copy(), Fe[3:].copy()
        if _QUADS:
            _thrust_vectors(Rq, thrust, Rs, thr)
            U = _applied(B, thr)
            s, st = quad_bank_step(Rq, wq, thrust, Jq, Jqinv, Lam, Rs, lbar, p, phi, wn, zeta, lag, h)
            if s:
                sat[0] += 1.0
            stops += st
        xs, Rs, vs, ws = rigid_step(xs, Rs, vs, ws, h, m, J, Jinv, g, U, z3, f, tau, z3)
        if hist.shape[0] > 1:
            push_state(hist, k * sub + jj + 1, xs, Rs, vs, ws)
    copy_vec(x, xs)
    copy_mat(R, Rs)
    copy_vec(v, vs)
    copy_vec(w, ws)


def _run_loop(
    k: int,
    k_stop: int,
    resume: bool,
    need: int,
    limits: Any,
    plant: Any,
    bank: Any,
    env: Any,
    sensor: Any,
    ctrl: Any,
    ref: Any,
    alloc: Any,
    log: Any,
    work: Any,
) -> tuple[int, int]:
    """Run control steps from k on; return ``(what, k)`` when Python is needed (module constants; template).

    Parameters
    ----------
    k : int
        Control step to run.
    k_stop : int
        Return PAUSE before control step k_stop (progress reports).
    resume : bool
        Step k's command was allocated in Python (after NEED_ALLOCATION): ``work``'s Lambda holds it.
    need : int
        Normals one control step reads (measurement noise, then the OU steps).
    limits, plant, bank, env, sensor, ctrl, ref, alloc, log, work : NamedTuple
        The records of the module docstring.

    Returns
    -------
    what : int
        DONE (k was the last step), DIVERGED (at step k, logged), NEED_ALLOCATION (step k's command
        in ``work``'s U needs Python), NEED_NORMALS (refill before step k), PAUSE (before step k).
    k : int
    """
    # read the records once (each attribute read of an array counts a reference; not per step)
    x, R, v, w, sub = plant.x, plant.R, plant.v, plant.w, plant.sub
    cursor, normals = sensor.cursor, sensor.normals
    lR, lx, lV, ldiss, lU, lL, lsat = log.R, log.x, log.V, log.diss, log.U, log.Lambda, log.saturated
    Lam, U, meas, row, Fe = work.Lambda, work.U, work.meas, work.row, work.Fe
    n = Lam.shape[0]
    rx, rR = ref.x, ref.R
    d_e = ctrl.d_e
    n_ctrl = plant.t.shape[0]
    while True:
        if not resume:
            if k >= k_stop:
                return PAUSE, k
            if cursor[0] + need > normals.shape[0]:
                return NEED_NORMALS, k
            st, cursor[0], V, diss = _step(k, k * sub, (x, R, v, w), sensor, cursor[0], ctrl, ref, alloc, meas, U,
                                           row)  # fmt: skip
            lV[k], ldiss[k] = V, diss
            copy_vec(lU[k], U)
            if st != OPTIMAL:
                return NEED_ALLOCATION, k
            row_lambda(row, Lam)
            lsat[k] = row_saturated(row, n)
        resume = False
        copy_mat(lR[k], R)
        xe = x + R @ d_e
        copy_vec(lx[k], xe)
        if _QUADS:
            _thrust_vectors(bank.R, bank.thrust, R, lL[k])
        else:
            copy_mat(lL[k], Lam)
        if _diverged(xe, rx[k], R, rR[k], limits.pos2, limits.cos_att):
            return DIVERGED, k
        if k == n_ctrl - 1:
            return DONE, k
        _integrate(k, plant, bank, env, sensor, Lam, Fe)
        k += 1


# The templates' compile-time names (placeholders; each variant has its own values, see ``specialise``):
# whether the quadrotor bank runs, the control step and the integration kernel.
_QUADS = False
_step: Any = None
_integrate: Any = None


@cache
def _integrate_for(quads: bool) -> Any:
    """The integration kernel of the rigid plant, or with the quadrotor bank (``quads``)."""
    return specialise(_integrate_steps, "integrate_quadrotors" if quads else "integrate_rigid", "always", _QUADS=quads)


@cache
def loop_for(law: int, alloc: int, quads: bool) -> Any:
    """The compiled loop for control-law kind ``law`` (``ctrl.kind``), allocator kind ``alloc`` (``alloc.kind``)
    and plant (``quads``: the quadrotor bank runs); numba compiles it on its first call.

    Call it as ``loop_for(...)(k, k_stop, resume, need, limits, plant, bank, env, sensor, ctrl, ref, alloc,
    log, work)``; the loop's docstring has the arguments and the result.
    """
    si = step_index(law, alloc)
    name = f"run_loop_{si}_{'quadrotors' if quads else 'rigid'}"
    return specialise(_run_loop, name, _step=STEPS[si], _integrate=_integrate_for(quads), _QUADS=quads)
