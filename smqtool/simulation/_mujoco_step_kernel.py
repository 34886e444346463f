"""Compiled (numba) pieces of the ``mujoco`` plant's fast loop (``simulate(..., plant="mujoco", engine="compiled")``).

MuJoCo's own step cannot be called from numba, so the loop
(:mod:`smqtool.simulation._loop_mujoco`) stays in Python and makes, per control
step, one call of its :func:`period_for` kernel (the frame state, the control step
of :mod:`smqtool.simulation._step_variants` for the run's law and allocator kind, and
the control-rate records) and, per MuJoCo step, ``mj_step1`` -> one :func:`mujoco_substep` call
-> ``mj_step2``. The maths is the reference loop's
(:class:`~smqtool.simulation.mujoco_loop.MujocoLoopPlant` driven by
``smqtool.simulation._loop_python``):

* the frame state is :meth:`MujocoLoopPlant._frame_state`'s, read from ``xmat``
  (the kinematics ``mj_step1`` or ``mj_kinematics`` computed for the current
  ``qpos``), ``qpos`` and ``qvel``;
* at the start of each MuJoCo step the external wrench of
  :func:`~smqtool.simulation._env_kernel.env_wrench` (F_O, the OU state advanced
  from pre-drawn normals) is turned into F_W with that step's R_o and applied by
  :func:`~smqtool.simulation._mujoco_kernel.attitude_controls` with the attitude
  loops;
* the delay buffer gets the state after MuJoCo step i - 1 when step i starts
  (``mj_step1`` has computed its kinematics then): the same rows the reference
  loop's hook stores after each step, one step later, which the measurement
  never needs earlier (it reads ``delay`` >= 1 steps back).
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.geometry._nb import copy_mat, copy_vec
from smqtool.simulation._env_kernel import env_wrench
from smqtool.simulation._mujoco_kernel import attitude_controls
from smqtool.simulation._sensor_kernel import push_state
from smqtool.simulation._step_kernel import OPTIMAL, row_lambda, row_saturated
from smqtool.simulation._step_variants import STEPS, specialise, step_index

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["frame_state", "mujoco_substep", "period_for"]


@nb.njit(cache=True)
def frame_state(
    xmat: FloatArray, qpos: FloatArray, qvel: FloatArray, fid: int, x_c: FloatArray,
    x: FloatArray, R: FloatArray, v: FloatArray, w: FloatArray,
) -> None:  # fmt: skip
    """The frame state (x_c^w F_W [m], R_o, v_c F_O [m/s], omega_o F_O [rad/s]) into x, R, v, w.

    As :meth:`~smqtool.simulation.mujoco_loop.MujocoLoopPlant._frame_state`, with its products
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
    att : tuple
        ``(ids (n, 5) int64, frame_id, Lambda (n, 3) F_O [N], lambda_bar (n,), J (n, 3, 3), gains (2,),
        x_c (3,))`` of :func:`~smqtool.simulation._mujoco_kernel.attitude_controls`.
    env : tuple
        ``(events, par, dist)`` of :func:`~smqtool.simulation._env_kernel.env_wrench`.
    normals : ndarray, shape (k,)
        Pre-drawn standard normals; ``at`` the next unread one.
    hist : ndarray, shape (D + 1, 18)
        Delay ring buffer (:mod:`smqtool.simulation._sensor_kernel`).
    work : tuple
        ``(x, R, v, w, Fe (6,), W (6,))`` work arrays.

    Returns
    -------
    int
        The next unread normal.
    """
    xmat, cvel, qpos, qvel, ctrl, xfrc = mj
    ids, fid, L, lam_bar, J, gains, x_c = att
    events, par, dist = env
    x, R, v, w, Fe, W = work
    frame_state(xmat, qpos, qvel, fid, x_c, x, R, v, w)
    if i > 0 and hist.shape[0] > 1:
        push_state(hist, i, x, R, v, w)
    if par[0] != 0.0:
        at = env_wrench(t, R, w, events, par, dist, normals, at, Fe)
        for a in range(3):  # F_O -> F_W
            W[a] = R[a, 0] * Fe[0] + R[a, 1] * Fe[1] + R[a, 2] * Fe[2]
            W[3 + a] = R[a, 0] * Fe[3] + R[a, 1] * Fe[4] + R[a, 2] * Fe[5]
    attitude_controls(xmat, cvel, ctrl, xfrc, ids, fid, L, lam_bar, J, gains, W, x_c)
    return at


@nb.njit(cache=True)
def _record(k: int, mj: Any, rec: Any, ref: Any, d_e: FloatArray, log: Any, x: FloatArray, R: FloatArray) -> bool:
    """Log the true state of control step k (attitude, tool point, actual thrust vectors); True if diverged."""
    xmat, _, _, force = mj
    _, _, body_ids, thrust_ids, limits = rec
    lR, lx, _, _, _, lL, _ = log
    copy_mat(lR[k], R)
    xe = x + R @ d_e
    copy_vec(lx[k], xe)
    for q in range(body_ids.shape[0]):  # actual thrust vectors lambda_i R_o^T R_i e3, F_O [N]
        b = xmat[body_ids[q]]
        lam = force[thrust_ids[q]]
        for a in range(3):
            lL[k, q, a] = lam * (b[2] * R[0, a] + b[5] * R[1, a] + b[8] * R[2, a])
    e = xe - ref[0][k]
    Rd = ref[3][k]
    tr = 0.0
    for a in range(3):
        for c in range(3):
            tr += Rd[a, c] * R[a, c]
    bad = not np.all(np.isfinite(e)) or e[0] * e[0] + e[1] * e[1] + e[2] * e[2] > limits[0]
    return bad or tr < 1.0 + 2.0 * limits[1]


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
    rec : tuple
        ``(fid, x_c (3,), body_ids (n,) int64, thrust_ids (n,) int64, limits (2,))``: frame body, system
        CoM x_c^o F_O [m], quadrotor bodies and thrust actuators, divergence limits
        (|e_x|^2 [m^2], cos of the attitude error).
    sensor : tuple
        ``(hist, noise, normals)`` of :func:`~smqtool.simulation._sensor_kernel.measure`; ``at`` the next
        unread normal.
    ctrl, ref, alloc : tuple
        :mod:`smqtool.simulation._step_kernel`.
    log : tuple
        ``(R (m, 3, 3), x (m, 3), V (m,), diss (m,), U (m, 6), Lambda (m, n, 3), saturated (m,) bool)``.
    work : tuple
        ``(x, R, v, w, meas, U (6,), row, Lambda (n, 3))``: the true state, the measured state, the command,
        the allocation row, the held thrust vectors (written when OPTIMAL).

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
    fid, x_c = rec[0], rec[1]
    hist, noise, normals = sensor
    x, R, v, w, meas, U, row, Lam = work
    frame_state(xmat, qpos, qvel, fid, x_c, x, R, v, w)
    st, at, V, diss = _step(k, k * sub, (x, R, v, w), hist, noise, normals, at, ctrl, ref, alloc, meas, U, row)
    n = Lam.shape[0]
    log[2][k], log[3][k] = V, diss
    copy_vec(log[4][k], U)
    if st == OPTIMAL:
        row_lambda(row, Lam)
        log[6][k] = row_saturated(row, n)
    return st, at, _record(k, mj, rec, ref, ctrl[1], log, x, R)


_step: Any = None  # the template's control step (placeholder; each variant has its own, :func:`period_for`)


@cache
def period_for(law: int, alloc: int) -> Any:
    """The compiled control period (``_control_period``, whose docstring has the arguments) for control-law
    kind ``law`` (``ctrl[0]``) and allocator kind ``alloc`` (``alloc[0]``); numba compiles it on its first call.

    Like the rigid plant's loops (:func:`~smqtool.simulation._loop_kernel.loop_for`), a run compiles
    only its own law and allocator kernel.
    """
    si = step_index(law, alloc)
    return specialise(_control_period, f"control_period_{si}", _step=STEPS[si])
