"""Closed-loop simulation: controller + allocation at the control rate, plant at the sim rate.

``simulate(platform, task, scenario, plant)`` runs the SE(3) controller (20) on
rank-6 designs or the S2Q controller (37) on two-quadrotor rank-5 designs,
allocates each commanded wrench with the fastest valid allocator (one allocator per run),
applies the policy of :mod:`smqtool.control.saturation` when a command is
infeasible (and counts it), and integrates the ``rigid`` plant (4) — or the
``quadrotors`` plant (frame (4) driven by the quadrotors' actual thrust vectors,
:mod:`smqtool.simulation.quadrotors`) — with a fixed step, zero-order hold on
the control and on external wrenches within a step.

Measurements: the controller sees the true state ``delay`` seconds late (rounded
to integration steps) with Gaussian noise (position, attitude as a random
rotation vector, velocity, rate). Mismatch scales the TRUE total mass and
locked inertia about the CoM (the controller keeps the design's values).
Unmodelled disturbances are Ornstein-Uhlenbeck forces (F_W) and torques (F_O).
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import make_allocator
from smqtool.control.reference import sample_reference
from smqtool.control.s2q import S2QController
from smqtool.control.saturation import NearestFeasible
from smqtool.control.se3 import Gains, SE3Controller
from smqtool.design.scenario import ScenarioSpec
from smqtool.errors import SmqError, TaskError
from smqtool.geometry.so3 import exp_so3, log_so3_many, rot_from_ypr, ypr_from_rot
from smqtool.model.actuation import analyse_actuation
from smqtool.model.platform import Platform
from smqtool.simulation.quadrotors import QuadrotorBank
from smqtool.simulation.result import Metrics, SimulationResult, TimeSeries
from smqtool.simulation.rigid import rigid_step
from smqtool.trajectory.inverse_dynamics import external_wrench_body, required_wrench
from smqtool.trajectory.task import Task

FloatArray = NDArray[np.float64]

__all__ = ["PLANTS", "simulate", "gains_for"]

PLANTS = ("rigid", "quadrotors")
#: Largest number of integration steps a run may ask for (memory guard).
MAX_STEPS = 20_000_000
#: A run stops as diverged past these errors.
DIVERGE_POSITION_M = 20.0
DIVERGE_ATTITUDE_RAD = np.radians(170.0)


def gains_for(scenario: ScenarioSpec, task: Task | None = None, override: Gains | None = None) -> Gains:
    """Gains by precedence: explicit override > scenario (or gains file) > task's ``controller`` > defaults."""
    if override is not None:
        return override
    layers = [scenario.gains] + ([task.spec.gains] if task is not None and task.spec.gains is not None else [])
    d = Gains()

    def pick(name: str) -> Any:
        for g in layers:
            v = getattr(g, name)
            if v is not None:
                return v
        return getattr(d, name)

    return Gains(
        k_x=float(pick("k_x")), k_r=float(pick("k_r")), k_v=float(pick("k_v")), eta=np.asarray(pick("eta"), dtype=float)
    )


def _event_wrench(platform: Platform, scenario: ScenarioSpec, t: float, R: FloatArray) -> FloatArray:
    """Sum of active external-wrench events at t, F_O at x_c, shape (6,)."""
    out = np.zeros(6)
    for e in scenario.events:
        if not (e.start <= t < e.end):
            continue
        f = R.T @ e.force if e.frame == "world" else e.force
        tau = R.T @ e.torque if e.frame == "world" else e.torque
        if isinstance(e.point, str):
            arm = platform.d_e if e.point == "tool-tip" else np.zeros(3)
        else:
            arm = e.point - platform.x_c
        out[:3] += f
        out[3:] += tau + np.cross(arm, f)
    return out


def simulate(
    platform: Platform,
    task: Task,
    scenario: ScenarioSpec,
    plant: str = "rigid",
    gains: Gains | None = None,
    solver: str = "auto",
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Run one closed-loop simulation.

    Parameters
    ----------
    platform : Platform
        The design (the controller's model; the true plant applies the scenario's mismatch).
    task : Task
    scenario : ScenarioSpec
    plant : {'rigid', 'quadrotors'}
    gains : Gains, optional
        Overrides the scenario's gains.
    solver : str
        Allocation solver (see :func:`smqtool.allocation.batch.make_allocator`).
    progress : callable, optional
        Called with the fraction done (0..1) now and then.

    Returns
    -------
    SimulationResult
        Also when the run diverges or meets an infeasible command under the
        ``stop`` policy: ``metrics.status`` says so and the series end there.
    """
    if plant not in PLANTS:
        raise SmqError(f"option --plant: unknown plant {plant!r} (one of: {', '.join(PLANTS)})")
    act = analyse_actuation(platform)
    g = gains_for(scenario, task, gains)
    h = 1.0 / scenario.sim_rate_hz
    ratio = scenario.sim_rate_hz / scenario.control_rate_hz
    sub = int(round(ratio))
    if abs(ratio - sub) > 1e-9 or sub < 1:
        raise SmqError(f"{scenario.source or 'scenario'}: sim_rate_hz must be an integer multiple of control_rate_hz")
    T = scenario.duration if scenario.duration is not None else task.duration
    t0 = task.start
    n_ctrl = int(np.floor(T * scenario.control_rate_hz + 1e-9)) + 1
    if n_ctrl * sub > MAX_STEPS:
        raise SmqError(
            f"{scenario.source or 'scenario'}: {T:g} s at {scenario.sim_rate_hz:g} Hz is {n_ctrl * sub:,} steps "
            f"(limit {MAX_STEPS:,}): shorten the duration or lower the rate"
        )
    for k, e in enumerate(scenario.events):
        if isinstance(e.point, str) and e.point == "tool-tip" and platform.tool_tip is None:
            raise TaskError(
                scenario.source or "scenario",
                f"events[{k}].point",
                f"tool-tip, but design {platform.name} has no tool_tip",
            )
    t_ctrl = t0 + np.arange(n_ctrl) / scenario.control_rate_hz
    ref = sample_reference(platform, task, t_ctrl)
    d_e = ref.d_e
    if act.rank == 6:
        ctrl: SE3Controller | S2QController = SE3Controller(platform, g, d_e)
        controller_name = "SE(3) tracking, Eq. (20)"
    elif act.rank == 5 and act.unactuated_axis is not None:
        ctrl = S2QController(platform, g, d_e)
        controller_name = "S2Q tracking in R^3 x S^2, Eq. (37)"
    else:
        raise SmqError(f"design {platform.name}: no controller for rank {act.rank} with {platform.n} quadrotors")
    # Expected external wrench (feed-forward), from the task, at the desired attitude.
    rw = required_wrench(platform, task, np.clip(t_ctrl, t0, t0 + task.duration))
    G_d = np.zeros((n_ctrl, 6))
    G_d[:, :3] = -platform.mbar * platform.gravity * rw.R[:, 2, :]
    F_e_ff = G_d - rw.U_static
    has_ff = bool(np.any(np.abs(F_e_ff) > 1e-12))
    # The task's expected external wrench is what the environment applies in the plant too
    # (scenario events add the unexpected ones).
    task_wrench = task.spec.external_wrench is not None

    # The true plant.
    m_true = platform.mbar * scenario.mass_scale
    J_true = platform.Jbar * scenario.inertia_scale
    J_inv = np.asarray(np.linalg.inv(J_true), dtype=np.float64)
    allocator = make_allocator(platform, solver)
    projector: NearestFeasible | None = None
    rng = np.random.default_rng(scenario.seed)

    # Initial state: on the reference with the scenario's pose error.
    R = ref.R[0] @ rot_from_ypr(*scenario.initial_attitude_error)
    x_tp = ref.x[0] + scenario.initial_position_error
    x = x_tp - R @ d_e
    w = R.T @ ref.R[0] @ ref.w[0]
    v = R.T @ ref.v[0] + np.cross(d_e, w)
    bank: QuadrotorBank | None = None
    if plant == "quadrotors":
        bank = QuadrotorBank(platform, scenario.low_level_bandwidth, scenario.low_level_damping, scenario.thrust_lag)
        hover = allocator.solve(platform.G(R))
        bank.reset(R, hover.Lambda if hover.feasible else NearestFeasible(platform)(platform.G(R)).Lambda)
    r_bar = (platform.d[-1] - platform.d[0]) / np.linalg.norm(platform.d[-1] - platform.d[0]) if act.rank == 5 else None

    # Measurement delay at the integration step's resolution: the controller at t sees the state
    # of t - delay_steps * h (the initial state until that much time has passed).
    delay_steps = int(round(scenario.delay / h))
    hist: deque[tuple[FloatArray, FloatArray, FloatArray, FloatArray]] = deque(maxlen=delay_steps + 1)
    hist.append((x.copy(), R.copy(), v.copy(), w.copy()))
    tau_c = scenario.correlation_time
    a_ou = np.exp(-h / tau_c)
    b_ou = np.sqrt(1 - a_ou * a_ou)
    dist_f = rng.standard_normal(3) * scenario.force_std
    dist_t = rng.standard_normal(3) * scenario.torque_std

    n = platform.n
    log = {
        k: np.zeros(s)
        for k, s in {
            "x": (n_ctrl, 3), "x_d": (n_ctrl, 3), "ypr": (n_ctrl, 3), "ypr_d": (n_ctrl, 3), "e_x": (n_ctrl, 3),
            "e_att": (n_ctrl,), "roll": (n_ctrl,), "V": (n_ctrl,), "dissipation": (n_ctrl,),
            "U_cmd": (n_ctrl, 6), "U_applied": (n_ctrl, 6),
            "Lambda": (n_ctrl, n, 3), "thrust_use": (n_ctrl, n), "tilt": (n_ctrl, n),
        }.items()
    }  # fmt: skip
    Rlog = np.zeros((n_ctrl, 3, 3))
    infeasible = np.zeros(n_ctrl, dtype=bool)
    saturated = np.zeros(n_ctrl, dtype=bool)
    B = platform.B
    status = "completed"
    wall0 = time.perf_counter()
    last = 0
    Lam = np.zeros((n, 3))
    for k in range(n_ctrl):
        tk = t_ctrl[k]
        # ---- measurement ---------------------------------------------------------------------
        xm, Rm, vm, wm = hist[0]
        if scenario.position_noise or scenario.attitude_noise or scenario.velocity_noise or scenario.rate_noise:
            xm = xm + scenario.position_noise * rng.standard_normal(3)
            Rm = Rm @ exp_so3(scenario.attitude_noise * rng.standard_normal(3))
            vm = vm + scenario.velocity_noise * rng.standard_normal(3)
            wm = wm + scenario.rate_noise * rng.standard_normal(3)
        # ---- control + allocation --------------------------------------------------------------
        U, V_k, diss_k = ctrl.fast(xm, Rm, np.concatenate([vm, wm]), ref.x[k], ref.v[k], ref.a[k], ref.R[k],
                                   ref.w[k], ref.w_dot[k], F_e_ff[k] if has_ff else None)  # fmt: skip
        res = allocator.solve(U)
        if res.feasible:
            Lam = res.Lambda
            saturated[k] = bool(res.active)
        else:
            infeasible[k] = True
            if scenario.infeasible_policy == "stop":
                status = f"stopped: infeasible command at t = {tk:.3f} s ({res.status})"
                break
            projector = projector or NearestFeasible(platform)
            Lam = projector(U).Lambda
        # ---- log (true state; angles are derived after the loop) -------------------------------
        Rlog[k] = R
        log["x"][k] = x + R @ d_e
        log["V"][k] = V_k
        log["dissipation"][k] = diss_k
        log["U_cmd"][k] = U
        log["Lambda"][k] = bank.thrust_vectors(R) if bank is not None else Lam
        last = k
        ex_k = log["x"][k] - ref.x[k]
        if (
            not np.all(np.isfinite(ex_k))
            or ex_k @ ex_k > DIVERGE_POSITION_M**2
            or np.trace(ref.R[k].T @ R) < 1.0 + 2.0 * np.cos(DIVERGE_ATTITUDE_RAD)
        ):
            status = f"diverged at t = {tk:.3f} s"
            break
        if k == n_ctrl - 1:
            break
        # ---- plant: `sub` integration steps with the command held ------------------------------
        for j in range(sub):
            ts = tk + j * h
            Fe = _event_wrench(platform, scenario, ts, R)
            if task_wrench:
                Fe += external_wrench_body(platform, task, R[None])[0]
            if scenario.force_std or scenario.torque_std:
                dist_f = a_ou * dist_f + b_ou * scenario.force_std * rng.standard_normal(3)
                dist_t = a_ou * dist_t + b_ou * scenario.torque_std * rng.standard_normal(3)
                Fe[:3] += R.T @ dist_f
                Fe[3:] += dist_t
            if scenario.roll_damping and r_bar is not None:
                Fe[3:] -= scenario.roll_damping * float(w @ r_bar) * r_bar
            if bank is not None:
                Uap = -B @ bank.thrust_vectors(R).reshape(-1)
                bank.step(h, R, Lam)
            else:
                Uap = -B @ Lam.reshape(-1)
            x, R, v, w = rigid_step(
                x, R, v, w, h, m_true, J_true, J_inv, platform.gravity, np.asarray(Uap, dtype=np.float64),
                _Z3, Fe[:3].copy(), Fe[3:].copy(), _Z3,
            )  # fmt: skip
            hist.append((x, R, v, w))
        if progress is not None and k % 500 == 0:
            progress(k / (n_ctrl - 1))
    m = last + 1
    _derive_angles(log, Rlog[:m], ref.R[:m], ref.x[:m], r_bar, platform, m)
    wall = time.perf_counter() - wall0
    if progress is not None:
        progress(1.0)
    series = TimeSeries(
        t=t_ctrl[:m], infeasible=infeasible[:m], saturated=saturated[:m], **{k: v[:m] for k, v in log.items()}
    )
    metrics = _metrics(platform, task, scenario, plant, controller_name, status, series, bank, wall, g)
    return SimulationResult(series=series, metrics=metrics, quadrotor_names=tuple(q.name for q in platform.quadrotors))


_Z3 = np.zeros(3)


def _derive_angles(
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


def _metrics(
    platform: Platform,
    task: Task,
    scenario: ScenarioSpec,
    plant: str,
    controller: str,
    status: str,
    s: TimeSeries,
    bank: QuadrotorBank | None,
    wall: float,
    g: Gains,
) -> Metrics:
    ex = np.linalg.norm(s.e_x, axis=1)
    sim_s = float(s.t[-1] - s.t[0]) if s.t.size > 1 else 0.0
    rank5 = analyse_actuation(platform).rank == 5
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
        joint_stop_steps=bank.stop_steps.tolist() if bank is not None else [0] * platform.n,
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
                          "thrust_lag_s": scenario.thrust_lag} if plant == "quadrotors" else None,
            "roll_damping_Nms": scenario.roll_damping,
            "infeasible_policy": scenario.infeasible_policy,
            "seed": scenario.seed,
        },
    )  # fmt: skip
