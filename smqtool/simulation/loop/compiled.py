"""The compiled closed loop of the ``rigid`` and ``quadrotors`` plants: Python side (``engine="compiled"``).

Packs a run (:class:`~smqtool.simulation.loop.run_setup.Setup`) into the records
(:mod:`smqtool.simulation.kernels.records`, each object's ``kernel_data()``) of the loop of
:func:`smqtool.simulation.kernels.loop.loop_for` and drives it. The kernel runs
whole stretches of the loop; it returns here only

* for a command its allocator kernel does not settle as OPTIMAL (an infeasible
  command, a hand-over to the SOCP, a non-finite command, an allocator without
  a kernel): :class:`~smqtool.simulation.loop.run_setup.Policy` solves it with the
  allocator's ``solve`` and applies the infeasibility policy, exactly as the
  reference loop (:mod:`smqtool.simulation.loop.python_loop`) does;
* to refill the pre-drawn standard normals: they are drawn from the run's
  generator in the reference loop's order (one stream, so drawing a block at
  once gives the same numbers as drawing 3 at a time), in blocks of
  :data:`BLOCK_STEPS` control steps;
* every :data:`BLOCK_STEPS` control steps for the progress callback, at a
  divergence and at the end.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.kernels.record import AllocatorData, no_kernel
from smqtool.control.signals import FrameState
from smqtool.simulation.kernels import loop as K
from smqtool.simulation.kernels.environment import EnvData, pack_environment
from smqtool.simulation.kernels.records import (
    LoopWork,
    limits,
    log_data,
    meas_work,
    reference_data,
    sensor_data,
)  # fmt: skip
from smqtool.simulation.loop.faults import LOST_POSITION_M, FaultRun
from smqtool.simulation.loop.run_setup import Log, Policy, Setup, hover_command
from smqtool.simulation.plants.base import PlantData, RigidPlant

FloatArray = NDArray[np.float64]

__all__ = ["BLOCK_STEPS", "control_loop_compiled"]

#: Control steps per block of pre-drawn normals and per progress report.
BLOCK_STEPS = 2000


def control_loop_compiled(
    c: Setup,
    plant: RigidPlant,
    s0: FrameState,
    log: Log,
    progress: Callable[[float], None] | None,
    fr: FaultRun | None = None,
) -> tuple[str, int]:
    """The loop of :func:`smqtool.simulation.loop.python_loop.control_loop_python`, compiled; same arguments and result.

    With faults (``fr``) the kernel also pauses before each control step at which one acts or is
    detected; the changes go into the records there (the thrust mapping in place, the stuck
    quadrotors' wrenches as events) and, after a detection, every command is allocated in Python
    (:class:`~smqtool.simulation.loop.run_setup.Policy` on the believed platform).

    ``plant`` is a reset :class:`~smqtool.simulation.plants.base.RigidPlant` or
    :class:`~smqtool.simulation.plants.base.QuadrotorsPlant`; its state (and bank) hold the final state after.
    """
    sc, rng, n = c.scenario, c.rng, c.platform.n
    # the reference loop's first draws: the OU states (Environment.__init__)
    dist = np.concatenate([rng.standard_normal(3) * sc.force_std, rng.standard_normal(3) * sc.torque_std])
    events, par = pack_environment(c.platform, c.task, c.env_scenario, c.r_bar, c.h)
    env = EnvData(events, par, dist)
    sensor, need_meas = sensor_data(c, s0, np.empty(0))
    need = need_meas + (6 * c.sub if par.ou else 0)
    cursor = sensor.cursor
    pdata, bank = plant.kernel_data(c.sub, c.t_ctrl)
    ctrl, ref = c.ctrl.kernel_data(), reference_data(c)
    alloc = c.allocator.kernel_data()
    ldata = log_data(log)
    Lam, U = np.zeros((n, 3)), np.zeros(6)
    work = LoopWork(Lam, U, meas_work(), np.empty(alloc.width), np.zeros(6))
    lim = limits()
    policy = Policy(c)
    n_ctrl = c.t_ctrl.size
    k, k_block, resume = 0, BLOCK_STEPS, False
    status = "completed"
    run_loop = K.loop_for(ctrl.kind, alloc.kind, pdata.actuators)  # this run's kinds only: compiles less
    if fr is not None:
        Lam[:] = hover_command(c, s0)  # the last command before step 0 (a quadrotor stuck from the start)
        pdata.B[:] = fr.thrust_mapping(c.platform.B)
    k_stop = k_block if fr is None else min(k_block, fr.next_change(0))
    while True:
        what, k = run_loop(k, k_stop, resume, need, lim, pdata, bank, env, sensor, ctrl, ref, alloc, ldata, work)
        resume = False
        if what == K.NEED_NORMALS:
            normals = np.concatenate([sensor.normals[int(cursor[0]) :], rng.standard_normal(need * BLOCK_STEPS)])
            sensor = sensor._replace(normals=normals)
            cursor[0] = 0
        elif what == K.PAUSE:
            if fr is not None and fr.due(k):
                env, alloc = _apply_faults(c, fr, k, Lam.copy(), pdata, env, policy, alloc)
                lim = lim._replace(pos2=LOST_POSITION_M**2) if fr.armed else lim
                work = work._replace(row=np.empty(alloc.width))
                run_loop = K.loop_for(ctrl.kind, alloc.kind, pdata.actuators)
            if k >= k_block:
                k_block += BLOCK_STEPS
                if progress is not None:
                    progress(k / max(n_ctrl - 1, 1))
            k_stop = k_block if fr is None else min(k_block, fr.next_change(k))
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
    plant.take_kernel_state(pdata, bank)
    return status, max(k, 0)


def _apply_faults(
    c: Setup,
    fr: FaultRun,
    k: int,
    last: FloatArray,
    pdata: PlantData,
    env: EnvData,
    policy: Policy,
    alloc: AllocatorData,
) -> tuple[EnvData, AllocatorData]:
    """The fault changes of control step k in the kernel's records (as :func:`~.python_loop.apply_faults`):
    the thrust mapping in place, the environment with the stuck wrenches; after a detection, the allocator
    record of Python allocation. ``last`` (n, 3) is step k - 1's command. Returns the (new) environment and
    allocator records."""
    plant_changed, alloc_changed = fr.apply(k, last)
    if plant_changed:
        pdata.B[:] = fr.thrust_mapping(c.platform.B)
        if fr.events:
            sc = replace(c.env_scenario, events=c.env_scenario.events + fr.events)
            events, par = pack_environment(c.platform, c.task, sc, c.r_bar, c.h)
            env = EnvData(events, par, env.dist)
    if alloc_changed and fr.allocator is not None:
        policy.use(fr.allocator)
        alloc = no_kernel(c.platform.n)
    return env, alloc
