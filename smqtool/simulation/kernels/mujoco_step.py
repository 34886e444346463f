"""Compiled (numba) pieces of the ``mujoco`` plant's fast loop (``simulate(..., plant="mujoco", engine="compiled")``).

MuJoCo's own step cannot be called from numba, so the loop
(:mod:`smqtool.simulation.loop.mujoco_compiled`) stays in Python and makes, per control
step, one call of its :func:`period_for` kernel (the frame state, the control step
of :mod:`smqtool.simulation.kernels.step_variants` for the run's law and allocator kind, and
the control-rate records) and, per MuJoCo step, ``mj_step1`` -> one :func:`mujoco_substep` call
-> ``mj_step2``. The maths is the reference loop's
(:class:`~smqtool.simulation.plants.mujoco_adapter.MujocoLoopPlant` driven by
``smqtool.simulation.loop.python_loop``):

* the frame state is :meth:`MujocoLoopPlant._frame_state`'s, read from ``xmat``
  (the kinematics ``mj_step1`` or ``mj_kinematics`` computed for the current
  ``qpos``), ``qpos`` and ``qvel``;
* at the start of each MuJoCo step the external wrench of
  :func:`~smqtool.simulation.kernels.environment.env_wrench` (F_O, the OU state advanced
  from pre-drawn normals) is turned into F_W with that step's R_o and applied by
  :func:`~smqtool.simulation.kernels.mujoco_controls.attitude_controls` with the attitude
  loops;
* the delay buffer gets the state after MuJoCo step i - 1 when step i starts
  (``mj_step1`` has computed its kinematics then): the same rows the reference
  loop's hook stores after each step, one step later, which the measurement
  never needs earlier (it reads ``delay`` >= 1 steps back).
"""

from __future__ import annotations

from functools import cache
from typing import Any, NamedTuple

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.geometry._nb import copy_mat, copy_vec
from smqtool.simulation.kernels.environment import env_wrench
from smqtool.simulation.kernels.mujoco_controls import attitude_controls
from smqtool.simulation.kernels.sensor import push_state
from smqtool.simulation.kernels.step import OPTIMAL, row_lambda, row_saturated
from smqtool.simulation.kernels.step_variants import STEPS, specialise, step_index

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["MujocoAttitude", "MujocoRecord", "PeriodWork", "SubstepWork", "frame_state", "mujoco_substep",
           "period_for"]  # fmt: skip


class MujocoAttitude(NamedTuple):
    """The attitude loops of :func:`~smqtool.simulation.kernels.mujoco_controls.attitude_controls`: MuJoCo's ``ids``
    (n, 5) int64 and ``frame`` body, the held thrust vectors ``Lambda`` (n, 3) F_O [N], ``lam_bar`` (n,) [N],
    the quadrotors' ``J`` (n, 3, 3) [kg m^2], ``gains`` (2,) (bandwidth [rad/s], damping), ``x_c`` (3,) F_O [m]
    (:class:`~smqtool.simulation.plants.mujoco_plant.MujocoKernelData` with the loop's Lambda)."""

    ids: IntArray
    frame: int
    Lambda: FloatArray
    lam_bar: FloatArray
    J: FloatArray
    gains: FloatArray
    x_c: FloatArray


class MujocoRecord(NamedTuple):
    """What the control-rate records read: the ``frame`` body, the system CoM ``x_c`` (3,) F_O [m], the
    quadrotor bodies ``body_ids`` and thrust actuators ``thrust_ids`` (n,) int64, the divergence ``limits``
    (:class:`~smqtool.simulation.kernels.records.Limits`)."""

    frame: int
    x_c: FloatArray
    body_ids: IntArray
    thrust_ids: IntArray
    limits: Any


class PeriodWork(NamedTuple):
    """The control period's work arrays: the true state x, R, v, w, the measured state ``meas``
    (:class:`~smqtool.simulation.kernels.records.MeasWork`), the command ``U`` (6,), the allocation ``row``,
    the held thrust vectors ``Lambda`` (n, 3) [N] (written when OPTIMAL)."""

    x: FloatArray
    R: FloatArray
    v: FloatArray
    w: FloatArray
    meas: Any
    U: FloatArray
    row: FloatArray
    Lambda: FloatArray


class SubstepWork(NamedTuple):
    """A MuJoCo step's work arrays: the frame state x, R, v, w, the external wrench ``Fe`` (6,) F_O and ``W``
    (6,) F_W [N, N m]."""

    x: FloatArray
    R: FloatArray
    v: FloatArray
    w: FloatArray
    Fe: FloatArray
    W: FloatArray


@nb.njit(cache=True)
def frame_state(
    xmat: FloatArray, qpos: FloatArray, qvel: FloatArray, fid: int, x_c: FloatArray,
    x: FloatArray, R: FloatArray, v: FloatArray, w: FloatArray,
) -> None:  # fmt: skip
    """The frame state (x_c^w F_W [m], R_o, v_c F_O [m/s], omega_o F_O [rad/s]) into x, R, v, w.

    As :meth:`~smqtool.simulation.plants.mujoco_adapter.MujocoLoopPlant._frame_state`, with its products
    through the same BLAS calls, so that both round alike (an unstable loop amplifies any
    rounding difference exponentially): ``xmat`` (nbody, 9) must hold the kinematics of the
    current ``qpos``.
    """
    b = xmat[fid]
    for a in range(3):
        w[a], x[a] = qvel[3 + a], qpos[a]
        for c in range(3):
            R[a, c] = b[3 * a + c]
    copy_vec(v, R.T @ qvel[0:3])
    if x_c[0] != 0.0 or x_c[1] != 0.0 or x_c[2] != 0.0:
        x += R @ x_c
        v[0] += w[1] * x_c[2] - w[2] * x_c[1]
        v[1] += w[2] * x_c[0] - w[0] * x_c[2]
        v[2] += w[0] * x_c[1] - w[1] * x_c[0]


@nb.njit(cache=True)
def mujoco_substep(
    t: float, i: int, mj: Any, att: Any, env: Any, normals: FloatArray, at: int, hist: FloatArray, work: Any
) -> int:
    """Between ``mj_step1`` and ``mj_step2`` of MuJoCo step i (at t [s]): wrench, attitude loops, delay buffer.

    Parameters
    ----------
    t : float
        Time at the start of the step [s].
    i : int
        Index of the step in the run (its start state is the state after i steps).
    mj : tuple
        ``(xmat (nbody, 9), cvel (nbody, 6), qpos, qvel, ctrl (nu,), xfrc (nbody, 6))``: MjData's arrays.
    att : MujocoAttitude
        The attitude loops.
    env : EnvData
        The environment of :func:`~smqtool.simulation.kernels.environment.env_wrench`.
    normals : ndarray, shape (k,)
        Pre-drawn standard normals; ``at`` the next unread one.
    hist : ndarray, shape (D + 1, 18)
        Delay ring buffer (:mod:`smqtool.simulation.kernels.sensor`).
    work : SubstepWork
        Work arrays.

    Returns
    -------
    int
        The next unread normal.
    """
    xmat, cvel, qpos, qvel, ctrl, xfrc = mj
    fid, x_c = att.frame, att.x_c
    x, R, v, w, Fe, W = work.x, work.R, work.v, work.w, work.Fe, work.W
    frame_state(xmat, qpos, qvel, fid, x_c, x, R, v, w)
    if i > 0 and hist.shape[0] > 1:
        push_state(hist, i, x, R, v, w)
    if env.par.active:
        at = env_wrench(t, R, w, env.events, env.par, env.dist, normals, at, Fe)
        for a in range(3):  # F_O -> F_W
            W[a] = R[a, 0] * Fe[0] + R[a, 1] * Fe[1] + R[a, 2] * Fe[2]
            W[3 + a] = R[a, 0] * Fe[3] + R[a, 1] * Fe[4] + R[a, 2] * Fe[5]
    attitude_controls(xmat, cvel, ctrl, xfrc, att.ids, fid, att.Lambda, att.lam_bar, att.J, att.gains, W, x_c)
    return at


@nb.njit(cache=True)
def _record(k: int, mj: Any, rec: Any, ref: Any, d_e: FloatArray, log: Any, x: FloatArray, R: FloatArray) -> bool:
    """Log the true state of control step k (attitude, tool point, actual thrust vectors); True if diverged."""
    xmat, _, _, force = mj
    body_ids, thrust_ids, limits = rec.body_ids, rec.thrust_ids, rec.limits
    lL = log.Lambda
    copy_mat(log.R[k], R)
    xe = x + R @ d_e
    copy_vec(log.x[k], xe)
    for q in range(body_ids.shape[0]):  # actual thrust vectors lambda_i R_o^T R_i e3, F_O [N]
        b = xmat[body_ids[q]]
        lam = force[thrust_ids[q]]
        for a in range(3):
            lL[k, q, a] = lam * (b[2] * R[0, a] + b[5] * R[1, a] + b[8] * R[2, a])
    e = xe - ref.x[k]
    Rd = ref.R[k]
    tr = 0.0
    for a in range(3):
        for c in range(3):
            tr += Rd[a, c] * R[a, c]
    bad = not np.all(np.isfinite(e)) or e[0] * e[0] + e[1] * e[1] + e[2] * e[2] > limits.pos2
    return bad or tr < 1.0 + 2.0 * limits.cos_att


def _control_period(
    k: int, sub: int, mj: Any, rec: Any, sensor: Any, at: int, ctrl: Any, ref: Any, alloc: Any, log: Any, work: Any
) -> tuple[int, int, bool]:
    """Control step k on the state after k control periods: frame state, measurement, control, allocation,
    the control-rate records and the divergence check.

    Parameters
    ----------
    k, sub : int
        Control step; MuJoCo steps per control step.
    mj : tuple
        ``(xmat, qpos, qvel, actuator_force)``: MjData's arrays, kinematics of the current ``qpos``.
    rec : MujocoRecord
        What the records read.
    sensor : SensorData
        The sensor (its ``cursor`` is unused: ``at`` is the next unread normal).
    ctrl, ref, alloc, log : NamedTuple
        :class:`~smqtool.control.records.ControllerData`, :class:`~smqtool.simulation.kernels.records.ReferenceData`,
        :class:`~smqtool.allocation.kernels.record.AllocatorData`, :class:`~smqtool.simulation.kernels.records.LogData`.
    work : PeriodWork
        Work arrays.

    Returns
    -------
    status : int
        The allocator's status (OPTIMAL: ``Lambda`` holds the allocation; else Python decides on U).
    at : int
        The next unread normal.
    diverged : bool
        Whether the logged state is past the divergence limits.
    """
    xmat, qpos, qvel, _ = mj
    x, R, v, w, U, row, Lam = work.x, work.R, work.v, work.w, work.U, work.row, work.Lambda
    frame_state(xmat, qpos, qvel, rec.frame, rec.x_c, x, R, v, w)
    st, at, V, diss = _step(k, k * sub, (x, R, v, w), sensor, at, ctrl, ref, alloc, work.meas, U, row)
    n = Lam.shape[0]
    log.V[k], log.diss[k] = V, diss
    copy_vec(log.U[k], U)
    if st == OPTIMAL:
        row_lambda(row, Lam)
        log.saturated[k] = row_saturated(row, n)
    return st, at, _record(k, mj, rec, ref, ctrl.d_e, log, x, R)


_step: Any = None  # the template's control step (placeholder; each variant has its own, :func:`period_for`)


@cache
def period_for(law: int, alloc: int) -> Any:
    """The compiled control period (``_control_period``, whose docstring has the arguments) for control-law
    kind ``law`` (``ctrl.kind``) and allocator kind ``alloc`` (``alloc.kind``); numba compiles it on its first call.

    Like the rigid plant's loops (:func:`~smqtool.simulation.kernels.loop.loop_for`), a run compiles
    only its own law and allocator kernel.
    """
    si = step_index(law, alloc)
    return specialise(_control_period, f"control_period_{si}", _step=STEPS[si])
