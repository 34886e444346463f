"""What a simulation run records after its loop: angles and errors from the logged states, and the metrics.

Used by :func:`smqtool.simulation.loop.runner.simulate`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from smqtool.control.se3 import Gains
from smqtool.geometry.so3 import log_so3_many, ypr_from_rot
from smqtool.model.platform import Platform
from smqtool.simulation.plants.base import JointStops
from smqtool.simulation.result import Metrics, TimeSeries
from smqtool.simulation.scenario.spec import ScenarioSpec
from smqtool.trajectory.tasks.task import Task

FloatArray = NDArray[np.float64]

__all__ = ["derive_angles", "run_metrics"]


def derive_angles(
    log: dict[str, FloatArray],
    R: FloatArray,
    Rd: FloatArray,
    xd: FloatArray,
    r_bar: FloatArray | None,
    platform: Platform,
    m: int,
) -> None:
    """Fill the logged errors, angles and actuator use from the logged states (vectorised)."""
    log["x_d"][:m] = xd
    log["e_x"][:m] = log["x"][:m] - xd
    log["ypr"][:m] = ypr_from_rot(R)
    log["ypr_d"][:m] = ypr_from_rot(Rd)
    rotvec = log_so3_many(np.einsum("kji,kjl->kil", Rd, R))  # log(R_d^T R)
    if r_bar is None:
        log["e_att"][:m] = np.linalg.norm(rotvec, axis=1)
    else:
        a = np.einsum("kij,j->ki", R, r_bar)
        b = np.einsum("kij,j->ki", Rd, r_bar)
        log["e_att"][:m] = np.arccos(np.clip(np.sum(a * b, axis=1), -1.0, 1.0))
        log["roll"][:m] = rotvec @ r_bar  # rotation about the bar relative to R_d (Lemma 1)
    L = log["Lambda"][:m]
    nrm = np.linalg.norm(L, axis=2)
    log["thrust_use"][:m] = nrm / platform.max_thrust
    cosang = np.sum(platform.p[None] * L, axis=2) / np.maximum(nrm, 1e-12)
    log["tilt"][:m] = np.arccos(np.clip(cosang, -1.0, 1.0))
    log["U_applied"][:m] = -np.einsum("ij,kj->ki", platform.B, L.reshape(m, -1))


def _rms(a: FloatArray) -> float:
    return float(np.sqrt(np.mean(a * a))) if a.size else 0.0


def run_metrics(
    platform: Platform,
    task: Task,
    scenario: ScenarioSpec,
    plant: str,
    controller: str,
    status: str,
    s: TimeSeries,
    stops: JointStops,
    wall: float,
    g: Gains,
) -> Metrics:
    ex = np.linalg.norm(s.e_x, axis=1)
    sim_s = float(s.t[-1] - s.t[0]) if s.t.size > 1 else 0.0
    rank5 = platform.actuation.rank == 5
    return Metrics(
        design=platform.name,
        task=task.name,
        scenario=scenario.name,
        plant=plant,
        controller=controller,
        status=status,
        simulated_s=sim_s,
        position_rms_m=_rms(ex),
        position_max_m=float(ex.max()) if ex.size else 0.0,
        attitude_rms_deg=float(np.degrees(_rms(s.e_att))),
        attitude_max_deg=float(np.degrees(s.e_att.max())) if s.e_att.size else 0.0,
        attitude_kind="pointing direction" if rank5 else "rotation angle of R_d^T R_o",
        roll_rms_deg=float(np.degrees(_rms(s.roll))) if rank5 else None,
        roll_max_deg=float(np.degrees(np.abs(s.roll).max())) if rank5 and s.roll.size else None,
        peak_thrust_use=s.thrust_use.max(axis=0).tolist(),
        peak_tilt_deg=np.degrees(s.tilt.max(axis=0)).tolist(),
        joint_range_deg=np.degrees(platform.joint_range).tolist(),
        infeasible_steps=int(s.infeasible.sum()),
        saturated_steps=int(s.saturated.sum()),
        control_steps=int(s.t.size),
        joint_stop_steps=list(stops.steps),
        joint_time_on_stop_s=stops.time_on_stop_s,
        joint_peak_stop_torque_Nm=stops.peak_torque_Nm,
        control_rate_hz=scenario.control_rate_hz,
        sim_rate_hz=scenario.sim_rate_hz,
        wall_time_s=wall,
        real_time_factor=sim_s / wall if wall > 0 else float("inf"),
        settings={
            "gains": {"k_x": g.k_x, "k_r": g.k_r, "k_v": g.k_v, "eta": np.asarray(g.eta).tolist()},
            "sensor": {
                "position_noise_m": scenario.position_noise,
                "attitude_noise_deg": float(np.degrees(scenario.attitude_noise)),
                "velocity_noise_mps": scenario.velocity_noise,
                "rate_noise_degps": float(np.degrees(scenario.rate_noise)),
                "delay_s": scenario.delay,
                "delay_effective_s": round(scenario.delay * scenario.sim_rate_hz) / scenario.sim_rate_hz,
            },
            "disturbance": {"force_std_N": scenario.force_std, "torque_std_Nm": scenario.torque_std,
                            "correlation_time_s": scenario.correlation_time},
            "mismatch": {"mass_scale": scenario.mass_scale, "inertia_scale": scenario.inertia_scale},
            "low_level": {"bandwidth_radps": scenario.low_level_bandwidth, "damping": scenario.low_level_damping,
                          "thrust_lag_s": scenario.thrust_lag} if plant in ("quadrotors", "mujoco") else None,
            "roll_damping_Nms": scenario.roll_damping,
            "infeasible_policy": scenario.infeasible_policy,
            "seed": scenario.seed,
        },
    )  # fmt: skip
