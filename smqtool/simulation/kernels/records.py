"""The records the compiled closed loops pass to their kernels, and their packing from a run.

Kernel data moves as :class:`typing.NamedTuple` records (numba reads their attributes as it
reads a tuple's items, at the same cost): each object builds its own with ``kernel_data()``
(the controller: :class:`~smqtool.control.records.ControllerData`; the allocator:
:class:`~smqtool.allocation.kernels.record.AllocatorData`; the ``rigid`` / ``quadrotors`` plant:
:class:`~smqtool.simulation.plants.base.PlantData` and :class:`~smqtool.simulation.plants.base.BankData`;
MuJoCo's attitude loops: :class:`~smqtool.simulation.plants.mujoco_plant.MujocoKernelData`), and this
module holds the run's own: the sampled reference, the sensor, the logs, the divergence limits and
the loop's work arrays. Arrays are contiguous float64 unless noted; the kernels update the work,
log and sensor arrays in place.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from smqtool.control.signals import FrameState
from smqtool.simulation.kernels.sensor import SensorNoise, push_state
from smqtool.simulation.loop.run_setup import DIVERGE_ATTITUDE_RAD, DIVERGE_POSITION_M, Log, Setup

FloatArray = NDArray[np.float64]

__all__ = [
    "Limits", "LogData", "LoopWork", "MeasWork", "ReferenceData", "SensorData", "limits", "log_data", "meas_work",
    "reference_data", "sensor_data",
]  # fmt: skip


class ReferenceData(NamedTuple):
    """The sampled reference, (m,) control steps: F_W / F_D / F_O as in :class:`~smqtool.control.reference.Reference`.

    ``x, v, a`` (m, 3) [m, m/s, m/s^2], ``R`` (m, 3, 3), ``w, w_dot`` (m, 3) [rad/s, rad/s^2], and the
    feed-forward external wrench ``F_e`` (m, 6), F_O [N, N m] (zeros when there is none).
    """

    x: FloatArray
    v: FloatArray
    a: FloatArray
    R: FloatArray
    w: FloatArray
    w_dot: FloatArray
    F_e: FloatArray


class SensorData(NamedTuple):
    """The sensor of :func:`~smqtool.simulation.kernels.sensor.measure`.

    ``hist`` (D + 1, 18) the delay ring buffer, ``noise`` its :class:`SensorNoise`, ``normals`` (k,)
    the pre-drawn standard normals, ``cursor`` (1,) int64 the next unread one (the rigid loop's; the
    MuJoCo loop passes its index as an argument).
    """

    hist: FloatArray
    noise: SensorNoise
    normals: FloatArray
    cursor: NDArray[np.int64]


class LogData(NamedTuple):
    """The control-rate logs the kernels write: (m,) control steps, n quadrotors.

    ``R`` (m, 3, 3), tool point ``x`` (m, 3) F_W [m], ``V`` (m,) [J], ``diss`` (m,) [W], command
    ``U`` (m, 6) [N, N m], thrust vectors ``Lambda`` (m, n, 3) F_O [N], ``saturated`` (m,) bool.
    """

    R: FloatArray
    x: FloatArray
    V: FloatArray
    diss: FloatArray
    U: FloatArray
    Lambda: FloatArray
    saturated: NDArray[np.bool_]


class Limits(NamedTuple):
    """Divergence limits: |x_e - x_d|^2 [m^2] and the cosine of the attitude error [-]."""

    pos2: float
    cos_att: float


class MeasWork(NamedTuple):
    """Work arrays of the measured state: x (3,), R (3, 3), v (3,), w (3,)."""

    x: FloatArray
    R: FloatArray
    v: FloatArray
    w: FloatArray


class LoopWork(NamedTuple):
    """The rigid loop's work arrays: the held command ``Lambda`` (n, 3) [N], the last command ``U`` (6,),
    the measured state, the allocation ``row``, the external wrench ``Fe`` (6,) F_O [N, N m]."""

    Lambda: FloatArray
    U: FloatArray
    meas: MeasWork
    row: FloatArray
    Fe: FloatArray


def meas_work() -> MeasWork:
    """Zeroed measured-state work arrays."""
    return MeasWork(np.zeros(3), np.zeros((3, 3)), np.zeros(3), np.zeros(3))


def reference_data(c: Setup) -> ReferenceData:
    """The run's sampled reference and feed-forward wrench (zeros when there is none)."""
    r = c.ref
    F = c.F_e_ff if c.has_ff else np.zeros_like(c.F_e_ff)
    return ReferenceData(*(np.ascontiguousarray(a, dtype=np.float64) for a in (r.x, r.v, r.a, r.R, r.w, r.w_dot, F)))


def sensor_data(c: Setup, s0: FrameState, normals: FloatArray) -> tuple[SensorData, int]:
    """(the sensor record, normals per control step for the measurement) at the initial state s0."""
    sc = c.scenario
    delay_steps = int(round(sc.delay / c.h))
    hist = np.zeros((delay_steps + 1, 18))
    push_state(hist, 0, s0.x, s0.R, s0.v, s0.w)
    noisy = bool(sc.position_noise or sc.attitude_noise or sc.velocity_noise or sc.rate_noise)
    noise = SensorNoise(noisy, float(sc.position_noise), float(sc.attitude_noise), float(sc.velocity_noise),
                        float(sc.rate_noise))  # fmt: skip
    return SensorData(hist, noise, normals, np.zeros(1, dtype=np.int64)), 12 if noisy else 0


def log_data(log: Log) -> LogData:
    """The kernels' view of the run's records (the same arrays)."""
    se = log.series
    return LogData(log.R, se["x"], se["V"], se["dissipation"], se["U_cmd"], se["Lambda"], log.saturated)


def limits() -> Limits:
    """The divergence limits of :mod:`smqtool.simulation.loop.run_setup`."""
    return Limits(DIVERGE_POSITION_M**2, float(np.cos(DIVERGE_ATTITUDE_RAD)))
