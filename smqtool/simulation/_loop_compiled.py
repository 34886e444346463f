"""The compiled closed loop of the ``rigid`` and ``quadrotors`` plants: Python side (``engine="compiled"``).

Packs a run (:class:`~smqtool.simulation._setup.Setup`) into the arrays of
the loop of :func:`smqtool.simulation._loop_kernel.loop_for` and drives it. The kernel runs
whole stretches of the loop; it returns here only

* for a command its allocator kernel does not settle as OPTIMAL (an infeasible
  command, a hand-over to the SOCP, a non-finite command, an allocator without
  a kernel): :class:`~smqtool.simulation._setup.Policy` solves it with the
  allocator's ``solve`` and applies the infeasibility policy, exactly as the
  reference loop (:mod:`smqtool.simulation._loop_python`) does;
* to refill the pre-drawn standard normals: they are drawn from the run's
  generator in the reference loop's order (one stream, so drawing a block at
  once gives the same numbers as drawing 3 at a time), in blocks of
  :data:`BLOCK_STEPS` control steps;
* every :data:`BLOCK_STEPS` control steps for the progress callback, at a
  divergence and at the end.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.closed_form import ClosedFormAllocator
from smqtool.allocation.dual import DUAL_CERT_TOL, DualAllocator
from smqtool.control.s2q import S2QController
from smqtool.control.signals import FrameState
from smqtool.simulation import _loop_kernel as K
from smqtool.simulation._env_kernel import pack_environment
from smqtool.simulation._sensor_kernel import push_state
from smqtool.simulation._setup import DIVERGE_ATTITUDE_RAD, DIVERGE_POSITION_M, Log, Policy, Setup
from smqtool.simulation._step_kernel import ALLOC_CLOSED_FORM, ALLOC_DUAL, ALLOC_PYTHON
from smqtool.simulation.plant import QuadrotorsPlant, RigidPlant

FloatArray = NDArray[np.float64]

__all__ = ["BLOCK_STEPS", "control_loop_compiled", "pack_alloc", "pack_ctrl", "pack_ref", "pack_sensor"]

#: Control steps per block of pre-drawn normals and per progress report.
BLOCK_STEPS = 2000

_Z = np.zeros(1)
_Z2 = np.zeros((1, 1))


def pack_ctrl(c: Setup) -> tuple[Any, ...]:
    """The controller tuple of :mod:`smqtool.simulation._step_kernel` (SE(3) or S2Q, the model's values)."""
    p, g = c.platform, c.ctrl.gains
    if isinstance(c.ctrl, S2QController):
        kind, mats = 1, c.ctrl.packed()
    else:
        kind = 0
        mats = (np.zeros((6, 5)), np.zeros((6, 5)), np.zeros((6, 5)), np.zeros((5, 5)), np.zeros(6), np.zeros(6),
                np.zeros(3))  # fmt: skip
    eta = np.ascontiguousarray(g.eta, dtype=np.float64)
    return (kind, np.ascontiguousarray(c.ctrl.d_e, dtype=np.float64), float(p.mbar),
            np.ascontiguousarray(p.Jbar, dtype=np.float64), float(p.gravity), float(g.k_x), float(g.k_r),
            float(g.k_v), eta, mats)  # fmt: skip


def pack_ref(c: Setup) -> tuple[FloatArray, ...]:
    """The reference tuple of :mod:`smqtool.simulation._step_kernel` (feed-forward zeros when there is none)."""
    r = c.ref
    F = c.F_e_ff if c.has_ff else np.zeros_like(c.F_e_ff)
    return tuple(np.ascontiguousarray(a, dtype=np.float64) for a in (r.x, r.v, r.a, r.R, r.w, r.w_dot, F))


def pack_alloc(c: Setup) -> tuple[tuple[Any, ...], FloatArray]:
    """The allocator tuple of :mod:`smqtool.simulation._step_kernel` and an output row for it.

    The dual and closed-form allocators run their own kernel with their own data; others
    (``barrier``, ``socp``) have none here and every step goes to their ``solve``.
    """
    a = c.allocator
    n = c.platform.n
    if isinstance(a, DualAllocator):
        return (ALLOC_DUAL, a.D, n, a.tol, DUAL_CERT_TOL, False, _Z2, _Z2, 0.0), np.empty(a._width)
    if isinstance(a, ClosedFormAllocator):
        return (ALLOC_CLOSED_FORM, _Z, n, 0.0, 0.0, False, a._geo, a._lim, a._ell), np.empty(a._width)
    return (ALLOC_PYTHON, _Z, n, 0.0, 0.0, False, _Z2, _Z2, 0.0), np.empty(9 * n + 5)


def pack_sensor(c: Setup, s0: FrameState) -> tuple[FloatArray, FloatArray, int]:
    """(hist, noise, normals per control step for the measurement) of :mod:`smqtool.simulation._sensor_kernel`."""
    sc = c.scenario
    delay_steps = int(round(sc.delay / c.h))
    hist = np.zeros((delay_steps + 1, 18))
    push_state(hist, 0, s0.x, s0.R, s0.v, s0.w)
    noisy = bool(sc.position_noise or sc.attitude_noise or sc.velocity_noise or sc.rate_noise)
    noise = np.array([float(noisy), sc.position_noise, sc.attitude_noise, sc.velocity_noise, sc.rate_noise])
    return hist, noise, 12 if noisy else 0


def _plant_tuples(c: Setup, plant: RigidPlant) -> tuple[tuple[Any, ...], tuple[Any, ...], list[FloatArray]]:
    """(plant, bank, state arrays) tuples of :mod:`smqtool.simulation._loop_kernel` for a rigid/quadrotors plant."""
    s = plant.state()
    x, R, v, w = (np.array(a, dtype=np.float64) for a in (s.x, s.R, s.v, s.w))
    quads = isinstance(plant, QuadrotorsPlant)
    p = c.platform
    B = np.ascontiguousarray(p.B, dtype=np.float64)
    t = np.ascontiguousarray(c.t_ctrl, dtype=np.float64)
    tup = (x, R, v, w, c.h, c.sub, float(c.m_true), plant._J, plant._Jinv, float(p.gravity), B, quads, t)
    n = p.n
    if isinstance(plant, QuadrotorsPlant):
        b = plant.bank
        Jq = np.array([q.inertia for q in p.quadrotors])
        bank = (b.R, b.w, b.thrust, Jq, np.linalg.inv(Jq), p.max_thrust, p.p, p.joint_range, float(b.bandwidth),
                float(b.damping), float(b.thrust_lag), np.zeros(n), np.zeros(1))  # fmt: skip
    else:
        z = np.zeros(n)
        bank = (np.zeros((n, 3, 3)), np.zeros((n, 3)), z, np.zeros((n, 3, 3)), np.zeros((n, 3, 3)), z, np.zeros((n, 3)),
                z, 0.0, 0.0, 1.0, np.zeros(n), np.zeros(1))  # fmt: skip
    return tup, bank, [x, R, v, w]


def control_loop_compiled(
    c: Setup, plant: RigidPlant, s0: FrameState, log: Log, progress: Callable[[float], None] | None
) -> tuple[str, int]:
    """The loop of :func:`smqtool.simulation._loop_python.control_loop_python`, compiled; same arguments and result.

    ``plant`` is a reset :class:`~smqtool.simulation.plant.RigidPlant` or
    :class:`~smqtool.simulation.plant.QuadrotorsPlant`; its state (and bank) hold the final state after.
    """
    sc, rng, n = c.scenario, c.rng, c.platform.n
    # the reference loop's first draws: the OU states (Environment.__init__)
    dist = np.concatenate([rng.standard_normal(3) * sc.force_std, rng.standard_normal(3) * sc.torque_std])
    events, par = pack_environment(c.platform, c.task, sc, c.r_bar, c.h)
    hist, noise, need_meas = pack_sensor(c, s0)
    need = need_meas + (6 * c.sub if par[9] else 0)
    normals, cursor = np.empty(0), np.zeros(1, dtype=np.int64)
    ptup, bank, state = _plant_tuples(c, plant)
    ctrl, ref = pack_ctrl(c), pack_ref(c)
    alloc, row = pack_alloc(c)
    se = log.series
    ltup = (log.R, se["x"], se["V"], se["dissipation"], se["U_cmd"], se["Lambda"], log.saturated)
    Lam, U = np.zeros((n, 3)), np.zeros(6)
    work = (Lam, U, (np.zeros(3), np.zeros((3, 3)), np.zeros(3), np.zeros(3)), row, np.zeros(6))
    limits = (DIVERGE_POSITION_M**2, float(np.cos(DIVERGE_ATTITUDE_RAD)))
    policy = Policy(c)
    n_ctrl = c.t_ctrl.size
    k, k_stop, resume = 0, BLOCK_STEPS, False
    status = "completed"
    run_loop = K.loop_for(ctrl[0], alloc[0], bool(ptup[11]))  # this run's kinds only: compiles less
    while True:
        sensor = (hist, noise, normals, cursor)
        what, k = run_loop(k, k_stop, resume, need, limits, ptup, bank, (events, par, dist), sensor, ctrl, ref,
                           alloc, ltup, work)  # fmt: skip
        resume = False
        if what == K.NEED_NORMALS:
            normals = np.concatenate([normals[int(cursor[0]) :], rng.standard_normal(need * BLOCK_STEPS)])
            cursor[0] = 0
        elif what == K.PAUSE:
            k_stop += BLOCK_STEPS
            if progress is not None:
                progress(k / max(n_ctrl - 1, 1))
        elif what == K.NEED_ALLOCATION:
            L, stop = policy(k, U.copy(), log)
            if L is None:
                status, k = stop, k - 1
                break
            Lam[:] = L
            resume = True
        else:
            if what == K.DIVERGED:
                status = f"diverged at t = {c.t_ctrl[k]:.3f} s"
            break
    _finish(plant, state, bank)
    return status, max(k, 0)


def _finish(plant: RigidPlant, state: list[FloatArray], bank: tuple[Any, ...]) -> None:
    """Leave the plant object on the loop's final state (the bank's arrays were updated in place)."""
    x, R, v, w = state
    plant._s = FrameState(x.copy(), R.copy(), v.copy(), w.copy())
    if isinstance(plant, QuadrotorsPlant):
        plant.bank.stop_steps += bank[11].astype(int)
        plant.bank.saturated_steps += int(bank[12][0])
