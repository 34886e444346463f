"""Result objects of a closed-loop simulation: time series and metrics."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = ["Metrics", "SimulationResult", "TimeSeries"]


@dataclass(frozen=True)
class TimeSeries:
    """Logged at every control step (the control rate).

    Attributes
    ----------
    t : ndarray, shape (m,)
        [s].
    x, x_d : ndarray, shape (m, 3)
        Tracked point, actual (true state) and desired, F_W [m].
    ypr, ypr_d : ndarray, shape (m, 3)
        Frame attitude and desired attitude as ZYX [yaw, pitch, roll] [rad].
    e_x : ndarray, shape (m, 3)
        Position error of the tracked point (true state), F_W [m].
    e_att : ndarray, shape (m,)
        Attitude error (S3Q: rotation angle of R_d^T R_o; S2Q: pointing-direction angle) [rad].
    roll : ndarray, shape (m,)
        Rotation about the bar relative to the desired frame (S2Q, Lemma 1) [rad]; zeros for rank 6.
    V : ndarray, shape (m,)
        Lyapunov function (Theorem 1 / 2) evaluated on the controller's (measured) state [J].
    dissipation : ndarray, shape (m,)
        ``k_v |e|^2`` [W], the theorem's ``-dV/dt`` for the ideal closed loop.
    U_cmd, U_applied : ndarray, shape (m, 6)
        Commanded wrench and the wrench the thrust vectors produce, F_O at x_c [N, N m].
    Lambda : ndarray, shape (m, n, 3)
        Thrust vectors acting on the frame, F_O [N].
    thrust_use, tilt : ndarray, shape (m, n)
        |Lambda_i| / lambda_bar_i [-] and the angle to p_i [rad].
    infeasible, saturated : ndarray of bool, shape (m,)
        Commanded wrench infeasible (policy applied) / allocation on a constraint.
    """

    t: FloatArray
    x: FloatArray
    x_d: FloatArray
    ypr: FloatArray
    ypr_d: FloatArray
    e_x: FloatArray
    e_att: FloatArray
    roll: FloatArray
    V: FloatArray
    dissipation: FloatArray
    U_cmd: FloatArray
    U_applied: FloatArray
    Lambda: FloatArray
    thrust_use: FloatArray
    tilt: FloatArray
    infeasible: BoolArray
    saturated: BoolArray


@dataclass(frozen=True)
class Metrics:
    """Summary figures of a run (``metrics.json``); angles in degrees, lengths in metres."""

    design: str
    task: str
    scenario: str
    plant: str
    controller: str
    status: str
    simulated_s: float
    position_rms_m: float
    position_max_m: float
    attitude_rms_deg: float
    attitude_max_deg: float
    attitude_kind: str
    roll_rms_deg: float | None
    roll_max_deg: float | None
    peak_thrust_use: list[float]
    peak_tilt_deg: list[float]
    joint_range_deg: list[float]
    infeasible_steps: int
    saturated_steps: int
    control_steps: int
    joint_stop_steps: list[int]
    control_rate_hz: float
    sim_rate_hz: float
    wall_time_s: float
    real_time_factor: float
    settings: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict with stable keys (README, "simulate")."""
        return asdict(self)


@dataclass(frozen=True)
class SimulationResult:
    """A closed-loop run: what happened (time series) and how well (metrics)."""

    series: TimeSeries
    metrics: Metrics
    quadrotor_names: tuple[str, ...]
