"""The ``mujoco`` plant's fast closed loop (``simulate(..., plant="mujoco", engine="compiled")``).

A Python loop over control steps around MuJoCo's own stepping: per control step
one compiled :func:`~smqtool.simulation.kernels.mujoco_step.period_for` kernel
(sensor, controller, the allocator's kernel, the control-rate records), per
MuJoCo step ``mj_step1`` -> one compiled
:func:`~smqtool.simulation.kernels.mujoco_step.mujoco_substep` (external wrench,
attitude loops, delay buffer) -> ``mj_step2``, and after each control period
``mj_kinematics`` and the joint-stop check in Python (only when a stop's
constraint is active). Commands the allocator kernel does not settle as OPTIMAL
go to :class:`~smqtool.simulation.loop.run_setup.Policy`, as in
:mod:`smqtool.simulation.loop.compiled`; the random numbers are pre-drawn in
the reference loop's order (:data:`~smqtool.simulation.loop.compiled.BLOCK_STEPS`
control steps at a time). The results are the reference loop's
(:class:`~smqtool.simulation.plants.mujoco_adapter.MujocoLoopPlant` driven by
``smqtool.simulation.loop.python_loop``) to rounding.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.kernels.record import AllocatorData
from smqtool.control.signals import FrameState
from smqtool.errors import ArgumentError
from smqtool.simulation.kernels.environment import EnvData, pack_environment
from smqtool.simulation.kernels.mujoco_step import (
    MujocoAttitude,
    MujocoRecord,
    PeriodWork,
    SubstepWork,
    mujoco_substep,
    period_for,
)  # fmt: skip
from smqtool.simulation.kernels.records import limits, log_data, meas_work, reference_data, sensor_data
from smqtool.simulation.kernels.step import OPTIMAL
from smqtool.simulation.loop.compiled import BLOCK_STEPS
from smqtool.simulation.loop.faults import LOST_POSITION_M, FaultRun
from smqtool.simulation.loop.run_setup import Log, Policy, Setup, hover_command
from smqtool.simulation.plants.mujoco_adapter import MujocoLoopPlant

FloatArray = NDArray[np.float64]

__all__ = ["control_loop_mujoco"]


def _entry(kernel: Any, *args: Any) -> Callable[..., Any]:
    """The compiled kernel for these argument types, called without numba's per-call type dispatch.

    The dispatcher compiles (or loads from the cache) on this first call; its entry point then takes
    the same arguments (same types) and skips resolving the types of every nested record on each call.
    """
    kernel(*args)
    compiled = kernel.overloads.get(tuple(kernel.typeof_pyval(a) for a in args))
    return kernel if compiled is None else compiled.entry_point


def _environment(c: Setup, s0: FrameState) -> tuple[EnvData, Any, int]:
    """(environment record, sensor record with its first block of normals, normals per control step)."""
    sc, rng = c.scenario, c.rng
    # the reference loop's first draws: the OU states (Environment.__init__)
    dist = np.concatenate([rng.standard_normal(3) * sc.force_std, rng.standard_normal(3) * sc.torque_std])
    events, par = pack_environment(c.platform, c.task, c.env_scenario, c.r_bar, c.h)
    sensor, need_meas = sensor_data(c, s0, np.empty(0))
    need = need_meas + (6 * c.sub if par.ou else 0)
    return EnvData(events, par, dist), sensor._replace(normals=rng.standard_normal(need * BLOCK_STEPS)), need


def _work(n: int, width: int) -> tuple[PeriodWork, SubstepWork]:
    """The work arrays (the frame state shared by both) for n quadrotors and an allocation row of ``width``."""
    x, R, v, w = np.zeros(3), np.zeros((3, 3)), np.zeros(3), np.zeros(3)
    return PeriodWork(x, R, v, w, meas_work(), np.zeros(6), np.empty(width), np.zeros((n, 3))), SubstepWork(
        x, R, v, w, np.zeros(6), np.zeros(6)
    )


def _fault_step(
    fr: FaultRun,
    k: int,
    prev: FloatArray,
    plant: MujocoLoopPlant,
    policy: Policy,
    rec: MujocoRecord,
    alloc: AllocatorData,
    pwork: PeriodWork,
) -> tuple[MujocoRecord, AllocatorData, PeriodWork, bool]:
    """The fault changes of control step k (``prev``: step k - 1's command): the thrust fractions, the lost
    bound, after a detection Python allocation. Returns the records and whether the allocator changed (then
    the caller takes the period kernel's dispatcher: :func:`_entry`'s warm-up would overwrite step 0's log)."""
    _, alloc_changed = fr.apply(k, prev)
    plant.sim.set_thrust_fraction(fr.eff)
    rec = rec._replace(limits=rec.limits._replace(pos2=LOST_POSITION_M**2)) if fr.armed else rec
    if alloc_changed and fr.allocator is not None:
        policy.use(fr.allocator)
        alloc = fr.allocator.kernel_data()
        return rec, alloc, pwork._replace(row=np.empty(alloc.width)), True
    return rec, alloc, pwork, False


def control_loop_mujoco(
    c: Setup,
    plant: MujocoLoopPlant,
    s0: FrameState,
    log: Log,
    progress: Callable[[float], None] | None,
    fr: FaultRun | None = None,
) -> tuple[str, int]:
    """The loop of :func:`smqtool.simulation.loop.python_loop.control_loop_python` for a reset ``mujoco`` plant.

    Same arguments and result; ``plant``'s joint-stop counts and state are left as the reference loop leaves
    them. With faults (``fr``): :meth:`FaultRun.delivered`, and Python allocation after a detection.
    """
    rng, n, sim = c.rng, c.platform.n, plant.sim
    mjm, lay = sim.mujoco, plant.layout
    m, d = sim.model, sim.data
    env, sensor, need = _environment(c, s0)
    normals = sensor.normals
    ctrl, ref = c.ctrl.kernel_data(), reference_data(c)
    alloc = c.allocator.kernel_data()
    ldata = log_data(log)
    pwork, swork = _work(n, alloc.width)
    Lam, U = pwork.Lambda, pwork.U
    fid = int(lay.frame)
    rec = MujocoRecord(fid, lay.x_c, plant.body_ids.astype(np.int64), plant.thrust_ids.astype(np.int64), limits())
    pmj = (d.xmat, d.qpos, d.qvel, d.actuator_force)
    smj = (d.xmat, d.cvel, d.qpos, d.qvel, d.ctrl, d.xfrc_applied)
    att = MujocoAttitude(lay.ids, fid, Lam, lay.lam_bar, lay.J, lay.gains, lay.x_c)
    period = _entry(period_for(ctrl.kind, alloc.kind), 0, c.sub, pmj, rec, sensor, 0, ctrl, ref, alloc, ldata, pwork)
    scratch = (d.xmat, d.cvel, d.qpos, d.qvel, d.ctrl.copy(), d.xfrc_applied.copy())  # the warm-up writes these
    warm_env = EnvData(env.events, env.par, env.dist.copy())
    substep = _entry(mujoco_substep, 0.0, 0, scratch, att, warm_env, normals, 0, sensor.hist, swork)
    hist = sensor.hist
    step1, step2, kin = mjm.mj_step1, mjm.mj_step2, mjm.mj_kinematics
    policy = Policy(c)
    t_ctrl, h, sub, n_ctrl = c.t_ctrl, c.h, c.sub, c.t_ctrl.size
    on_stop, stop_torque = log.on_stop, log.stop_torque
    assert on_stop is not None and stop_torque is not None
    status, last, at = "completed", 0, 0
    kin(m, d)
    stops = plant.stop_check()
    prev = hover_command(c, s0) if fr is not None else Lam  # the thrust scale: set by the runner
    for k in range(n_ctrl):
        if fr is not None and fr.due(k):
            rec, alloc, pwork, changed = _fault_step(fr, k, prev, plant, policy, rec, alloc, pwork)
            period = period_for(ctrl.kind, alloc.kind) if changed else period  # the dispatcher: see _fault_step
        if at + need > normals.shape[0]:
            normals = np.concatenate([normals[at:], rng.standard_normal(need * BLOCK_STEPS)])
            sensor, at = sensor._replace(normals=normals), 0
        st, at, bad = period(k, sub, pmj, rec, sensor, at, ctrl, ref, alloc, ldata, pwork)
        if st != OPTIMAL:
            L, stop = policy(k, U.copy(), log)
            if L is None:
                status = stop
                break
            Lam[:] = L
        if stops is not None:
            on_stop[k], stop_torque[k] = stops
        last = k
        if bad:
            status = f"diverged at t = {t_ctrl[k]:.3f} s"
            break
        if k == n_ctrl - 1:
            break
        if st != OPTIMAL and not np.all(np.isfinite(Lam)):  # as MujocoLoopPlant.step
            raise ArgumentError("Lambda", f"must be finite, shape ({n}, 3), got {Lam.shape}")
        if fr is not None:
            prev = Lam.copy()
            Lam[:] = fr.delivered(prev)
        tk, i0 = t_ctrl[k], k * sub
        for j in range(sub):
            step1(m, d)
            at = substep(tk + j * h, i0 + j, smj, att, env, normals, at, hist, swork)
            step2(m, d)
        kin(m, d)
        stops = plant.stop_check(sub, sub * h)
        if progress is not None and k % 500 == 0:
            progress(k / (n_ctrl - 1))
    plant.refresh()
    return status, last
