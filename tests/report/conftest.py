"""Fixtures of the report tests: a small synthetic simulation result (no simulation run)."""

from __future__ import annotations

import numpy as np
import pytest

from smqtool.io.loader import load_design
from smqtool.simulation.result import Metrics, SimulationResult, TimeSeries


def synthetic_result(
    m: int = 60,
    status: str = "completed",
    nan_position: bool = False,
    infeasible: tuple[int, ...] = (),
    saturated: tuple[int, ...] = (),
    stops: bool = False,
) -> tuple:
    """(platform, SimulationResult) for the bundled s3q-prototype with ``m`` logged steps (seeded).

    ``infeasible`` / ``saturated``: the steps flagged so (their counts go into the metrics);
    ``stops``: with joint-stop records like the mujoco plant's (joint 0 on its stop over steps 10-19).
    """
    platform = load_design("s3q-prototype").platform
    n = platform.n
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, (m - 1) / 500.0, m)
    x = np.tile([0.0, 0.0, -1.5], (m, 1)) + 1e-3 * rng.standard_normal((m, 3))
    lam = np.tile(-platform.G()[:3] / n, (m, n, 1)).reshape(m, n, 3) + 0.01 * rng.standard_normal((m, n, 3))
    on_stop = stop_torque = None
    if stops:
        on_stop = np.zeros((m, n), dtype=bool)
        on_stop[10:20, 0] = True
        stop_torque = np.where(on_stop, 0.25, 0.0)
    series = TimeSeries(
        t=t, x=x, x_d=np.tile([0.0, 0.0, -1.5], (m, 1)), ypr=1e-3 * rng.standard_normal((m, 3)),
        ypr_d=np.zeros((m, 3)), e_x=x - [0.0, 0.0, -1.5], e_att=np.abs(1e-3 * rng.standard_normal(m)),
        roll=np.zeros(m), V=np.exp(-t), dissipation=np.exp(-t), U_cmd=np.tile(platform.G(), (m, 1)),
        U_applied=np.tile(platform.G(), (m, 1)), Lambda=lam,
        thrust_use=np.linalg.norm(lam, axis=2) / platform.max_thrust, tilt=np.full((m, n), 0.1),
        infeasible=np.isin(np.arange(m), infeasible), saturated=np.isin(np.arange(m), saturated),
        on_stop=on_stop, stop_torque=stop_torque,
    )  # fmt: skip
    ex = np.linalg.norm(series.e_x, axis=1)
    metrics = Metrics(
        design=platform.name, task="synthetic", scenario="ideal", plant="mujoco" if stops else "rigid",
        controller="S3Q (Eq. (20))",
        status=status, simulated_s=float(t[-1]), position_rms_m=float("nan") if nan_position else float(ex.mean()),
        position_max_m=float(ex.max()), attitude_rms_deg=0.1, attitude_max_deg=0.2,
        attitude_kind="rotation angle of R_d^T R_o", roll_rms_deg=None, roll_max_deg=None,
        peak_thrust_use=[0.5] * n, peak_tilt_deg=[5.7] * n, joint_range_deg=[30.0] * n,
        infeasible_steps=len(infeasible), saturated_steps=len(saturated), control_steps=m,
        joint_stop_steps=[20 if stops else 0] + [0] * (n - 1), control_rate_hz=500.0, sim_rate_hz=1000.0,
        wall_time_s=0.0, real_time_factor=float("inf"), settings={"seed": 0, "gains": {"eta": [1.0, 2.0]}},
        joint_time_on_stop_s=[10 / 500.0, 0.0, 0.0] if stops else None,
        joint_peak_stop_torque_Nm=[0.25, 0.0, 0.0] if stops else None,
    )  # fmt: skip
    names = tuple(q.name for q in platform.quadrotors)
    return platform, SimulationResult(series=series, metrics=metrics, quadrotor_names=names)


@pytest.fixture
def synthetic():
    """The :func:`synthetic_result` factory."""
    return synthetic_result
