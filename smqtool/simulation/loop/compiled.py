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

import numpy as np
from numpy.typing import NDArray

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
from smqtool.simulation.loop.run_setup import Log, Policy, Setup
from smqtool.simulation.plants.base import RigidPlant

FloatArray = NDArray[np.float64]

__all__ = ["BLOCK_STEPS", "control_loop_compiled"]

#: Control steps per block of pre-drawn normals and per progress report.
BLOCK_STEPS = 2000


def control_loop_compiled(
    c: Setup, plant: RigidPlant, s0: FrameState, log: Log, progress: Callable[[float], None] | None
) -> tuple[str, int]:
    """The loop of :func:`smqtool.simulation.loop.python_loop.control_loop_python`, compiled; same arguments and result.

    ``plant`` is a reset :class:`~smqtool.simulation.plants.base.RigidPlant` or
    :class:`~smqtool.simulation.plants.base.QuadrotorsPlant`; its state (and bank) hold the final state after.
    """
    sc, rng, n = c.scenario, c.rng, c.platform.n
    # the reference loop's first draws: the OU states (Environment.__init__)
    dist = np.concatenate([rng.standard_normal(3) * sc.force_std, rng.standard_normal(3) * sc.torque_std])
    events, par = pack_environment(c.platform, c.task, sc, c.r_bar, c.h)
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
    k, k_stop, resume = 0, BLOCK_STEPS, False
    status = "completed"
    run_loop = K.loop_for(ctrl.kind, alloc.kind, pdata.actuators)  # this run's kinds only: compiles less
    while True:
        what, k = run_loop(k, k_stop, resume, need, lim, pdata, bank, env, sensor, ctrl, ref, alloc, ldata, work)
        resume = False
        if what == K.NEED_NORMALS:
            normals = np.concatenate([sensor.normals[int(cursor[0]) :], rng.standard_normal(need * BLOCK_STEPS)])
            sensor = sensor._replace(normals=normals)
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
    plant.take_kernel_state(pdata, bank)
    return status, max(k, 0)
