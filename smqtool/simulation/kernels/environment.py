"""Compiled (numba) external wrench on the true plant: events, the task's wrench, OU disturbances, roll damping.

The same model as the readable reference (``smqtool.simulation.loop.python_loop``):
at the start of every integration step the environment applies

* each scenario event active at t (``start <= t < end``), a force and torque in
  F_W (turned into F_O with R_o^T) or in F_O, the force acting at an arm from
  the system CoM (F_O) -- the task's expected external wrench is packed as one
  more, always-active event after the scenario's;
* Ornstein-Uhlenbeck forces (F_W) and torques (F_O), advanced by one step from
  six pre-drawn standard normals (``dist`` holds their state in place);
* roll damping ``-b_u (omega . r_bar) r_bar`` about the bar (rank-5 designs).

:func:`pack_environment` turns a run's settings into the arrays the kernel reads.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np
from numpy.typing import NDArray

from smqtool.model.platform import Platform
from smqtool.simulation.scenario.spec import ScenarioSpec
from smqtool.trajectory.tasks.task import Task

FloatArray = NDArray[np.float64]

__all__ = ["EVENT_WIDTH", "EnvData", "EnvParams", "env_wrench", "pack_environment"]

#: One packed event row: start, end [s], world frame (1.0) or body (0.0), force (3) [N], torque (3) [N m], arm (3) [m].
EVENT_WIDTH = 12
#: Columns of an event row (the force, torque and arm start there).
EV_START, EV_END, EV_WORLD, EV_FORCE, EV_TORQUE, EV_ARM = 0, 1, 2, 3, 6, 9


class EnvParams(NamedTuple):
    """The environment's settings beside its events.

    Attributes
    ----------
    active : bool
        Any part applies (else the wrench is zero and nothing is read).
    a_ou, b_ou : float
        The OU factors ``exp(-h/tau)`` and ``sqrt(1 - a^2)``.
    force_std, torque_std : float
        OU stds [N, N m].
    roll_damping : float
        b_u [N m s] (zero without a bar).
    r_bar : ndarray, shape (3,)
        Unit bar direction, F_O (zeros without a bar).
    ou : bool
        A disturbance std is non-zero (six normals are read per step).
    """

    active: bool
    a_ou: float
    b_ou: float
    force_std: float
    torque_std: float
    roll_damping: float
    r_bar: FloatArray
    ou: bool


class EnvData(NamedTuple):
    """The environment of :func:`env_wrench`: ``events`` (m, EVENT_WIDTH), ``par``, the OU state ``dist`` (6,)."""

    events: FloatArray
    par: EnvParams
    dist: FloatArray


def pack_environment(
    platform: Platform, task: Task, scenario: ScenarioSpec, r_bar: FloatArray | None, h: float
) -> tuple[FloatArray, EnvParams]:
    """The environment of one run as arrays for :func:`env_wrench`.

    Parameters
    ----------
    platform, task, scenario
        The run (events, the task's external wrench, disturbance and damping settings).
    r_bar : ndarray, shape (3,), optional
        Unit bar direction, F_O (rank-5 designs), else None (no roll damping).
    h : float
        Integration step [s] (the OU discretisation).

    Returns
    -------
    events : ndarray, shape (m, EVENT_WIDTH)
        Scenario events, then the task's wrench (window (-inf, inf)) if it has one.
    par : EnvParams
    """
    rows = []
    for e in scenario.events:
        if isinstance(e.point, str):
            arm = platform.d_e if e.point == "tool-tip" else np.zeros(3)
        else:
            arm = e.point - platform.x_c
        rows.append([e.start, e.end, 1.0 if e.frame == "world" else 0.0, *e.force, *e.torque, *arm])
    ew = task.spec.external_wrench
    if ew is not None:
        arm = platform.d_e if ew.point == "tool-tip" else np.zeros(3)
        rows.append([-np.inf, np.inf, 1.0 if ew.frame == "world" else 0.0, *ew.force, *ew.torque, *arm])
    events = np.ascontiguousarray(np.array(rows, dtype=np.float64).reshape(-1, EVENT_WIDTH))
    a_ou = float(np.exp(-h / scenario.correlation_time))
    ou = bool(scenario.force_std or scenario.torque_std)
    damp = scenario.roll_damping if r_bar is not None else 0.0
    active = bool(events.shape[0] or ou or damp)
    rb = np.ascontiguousarray(np.zeros(3) if r_bar is None else r_bar, dtype=np.float64)
    par = EnvParams(active, a_ou, float(np.sqrt(1 - a_ou * a_ou)), float(scenario.force_std),
                    float(scenario.torque_std), float(damp), rb, ou)  # fmt: skip
    return events, par


@nb.njit(cache=True)
def env_wrench(
    t: float,
    R: FloatArray,
    w: FloatArray,
    events: FloatArray,
    par: EnvParams,
    dist: FloatArray,
    normals: FloatArray,
    at: int,
    Fe: FloatArray,
) -> int:
    """Write the external wrench at t into Fe; return the next unread index of ``normals``.

    Parameters
    ----------
    t : float
        Time [s] at the start of the integration step.
    R : ndarray, shape (3, 3)
        Frame attitude R_o at t.
    w : ndarray, shape (3,)
        Frame rate omega_o, F_O [rad/s].
    events, par : ndarray
        From :func:`pack_environment`.
    dist : ndarray, shape (6,)
        OU state: force (F_W) [N], torque (F_O) [N m]; advanced in place when ``par.ou``.
    normals : ndarray, shape (k,)
        Pre-drawn standard normals; six are read from ``at`` when ``par.ou`` (force, then torque).
    at : int
        Index of the next unread normal.
    Fe : ndarray, shape (6,)
        Output: F_O at x_c [N, N m].
    """
    for i in range(6):
        Fe[i] = 0.0
    f = np.empty(3)
    tau = np.empty(3)
    F, T, A = EV_FORCE, EV_TORQUE, EV_ARM
    for k in range(events.shape[0]):
        e = events[k]
        if not (e[EV_START] <= t < e[EV_END]):
            continue
        if e[EV_WORLD] != 0.0:
            for i in range(3):
                f[i] = R[0, i] * e[F] + R[1, i] * e[F + 1] + R[2, i] * e[F + 2]
                tau[i] = R[0, i] * e[T] + R[1, i] * e[T + 1] + R[2, i] * e[T + 2]
        else:
            for i in range(3):
                f[i] = e[F + i]
                tau[i] = e[T + i]
        Fe[0] += f[0]
        Fe[1] += f[1]
        Fe[2] += f[2]
        Fe[3] += tau[0] + (e[A + 1] * f[2] - e[A + 2] * f[1])
        Fe[4] += tau[1] + (e[A + 2] * f[0] - e[A] * f[2])
        Fe[5] += tau[2] + (e[A] * f[1] - e[A + 1] * f[0])
    if par.ou:
        a, bf, bt = par.a_ou, par.b_ou * par.force_std, par.b_ou * par.torque_std
        for i in range(3):
            dist[i] = a * dist[i] + bf * normals[at + i]
            dist[3 + i] = a * dist[3 + i] + bt * normals[at + 3 + i]
        at += 6
        for i in range(3):
            Fe[i] += R[0, i] * dist[0] + R[1, i] * dist[1] + R[2, i] * dist[2]
            Fe[3 + i] += dist[3 + i]
    if par.roll_damping != 0.0:
        rb = par.r_bar
        s = par.roll_damping * (w[0] * rb[0] + w[1] * rb[1] + w[2] * rb[2])
        for i in range(3):
            Fe[3 + i] -= s * rb[i]
    return at
