"""Closed-loop simulation: controller + allocation at the control rate, plant at the sim rate.

``simulate(platform, task, scenario, plant)`` runs the SE(3) controller (20) on
rank-6 designs or the S2Q controller (37) on two-quadrotor rank-5 designs,
allocates each commanded wrench with the fastest valid allocator (one allocator per run),
applies the policy of :mod:`smqtool.control.saturation` when a command is
infeasible (and counts it), and drives the true plant through the
:class:`~smqtool.simulation.plant.Plant` interface: ``rigid`` (Eq. (4)),
``quadrotors`` (frame (4) driven by the quadrotors' actual thrust vectors,
:mod:`smqtool.simulation.quadrotors`) or ``mujoco`` (the multibody model,
:mod:`smqtool.simulation.mujoco_loop`). The thrust command is held over a
control period; the plant integrates with a fixed step and takes the external
wrench (events, the task's wrench, disturbances) at the start of each step.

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
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import Allocator, make_allocator
from smqtool.control.reference import Reference, sample_reference
from smqtool.control.s2q import S2QController
from smqtool.control.saturation import NearestFeasible
from smqtool.control.se3 import Gains, SE3Controller
from smqtool.control.signals import FrameState
from smqtool.errors import ArgumentError, BudgetError, DesignError, TaskError
from smqtool.geometry.so3 import exp_so3, rot_from_ypr
from smqtool.model.platform import Platform
from smqtool.simulation._records import derive_angles, run_metrics
from smqtool.simulation.mujoco_loop import MujocoLoopPlant
from smqtool.simulation.mujoco_plant import import_mujoco
from smqtool.simulation.plant import Plant, QuadrotorsPlant, RigidPlant
from smqtool.simulation.result import SimulationResult, TimeSeries
from smqtool.simulation.spec import ScenarioSpec
from smqtool.trajectory.inverse_dynamics import external_wrench_body, required_wrench
from smqtool.trajectory.task import Task

FloatArray = NDArray[np.float64]

__all__ = ["PLANTS", "simulate", "gains_for"]

PLANTS = ("rigid", "quadrotors", "mujoco")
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
    plant : {'rigid', 'quadrotors', 'mujoco'}
        ``mujoco``: :class:`~smqtool.simulation.mujoco_loop.MujocoLoopPlant` (needs the mujoco package).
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
        raise ArgumentError("--plant", f"unknown plant {plant!r} (one of: {', '.join(PLANTS)})")
    if plant == "mujoco":
        import_mujoco()  # fails early, naming the package, without it
    g = gains_for(scenario, task, gains)
    c = _prepare(platform, task, scenario, plant, g, solver)
    s0 = _initial_state(c)
    true_plant = _make_plant(c, plant, s0)
    sensor = _Sensor(c, s0)
    env = _Environment(c)
    log = _Log.empty(c.t_ctrl.size, platform.n, plant == "mujoco")
    wall0 = time.perf_counter()
    status, last = _control_loop(c, true_plant, sensor, env, log, progress)
    m = last + 1
    derive_angles(log.series, log.R[:m], c.ref.R[:m], c.ref.x[:m], c.r_bar, platform, m)
    wall = time.perf_counter() - wall0
    if progress is not None:
        progress(1.0)
    series = TimeSeries(
        t=c.t_ctrl[:m],
        infeasible=log.infeasible[:m],
        saturated=log.saturated[:m],
        on_stop=log.on_stop[:m] if log.on_stop is not None else None,
        stop_torque=log.stop_torque[:m] if log.stop_torque is not None else None,
        **{k: v[:m] for k, v in log.series.items()},
    )
    stops = true_plant.joint_stops()
    metrics = run_metrics(platform, task, scenario, plant, c.controller_name, status, series, stops, wall, g)
    return SimulationResult(series=series, metrics=metrics, quadrotor_names=tuple(q.name for q in platform.quadrotors))


@dataclass(frozen=True)
class _Setup:
    """Everything fixed for one run: rates, reference, controller, feed-forward, true plant parameters."""

    platform: Platform
    task: Task
    scenario: ScenarioSpec
    h: float  # integration step [s]
    sub: int  # integration steps per control step
    t_ctrl: FloatArray  # (n_ctrl,) control times [s]
    ref: Reference
    d_e: FloatArray
    ctrl: SE3Controller | S2QController
    controller_name: str
    F_e_ff: FloatArray  # (n_ctrl, 6) expected external wrench, F_O [N, N m]
    has_ff: bool
    task_wrench: bool
    m_true: float
    J_true: FloatArray
    J_inv: FloatArray
    allocator: Allocator
    rng: np.random.Generator
    r_bar: FloatArray | None
    a_ou: float
    b_ou: float


def _steps(platform: Platform, task: Task, scenario: ScenarioSpec) -> tuple[float, int, FloatArray]:
    """(h, sub, t_ctrl): integration step, steps per control step, control times; checks the budget and events."""
    h = 1.0 / scenario.sim_rate_hz
    ratio = scenario.sim_rate_hz / scenario.control_rate_hz
    sub = int(round(ratio))
    if abs(ratio - sub) > 1e-9 or sub < 1:
        raise ArgumentError(scenario.source or "scenario", "sim_rate_hz must be an integer multiple of control_rate_hz")
    T = scenario.duration if scenario.duration is not None else task.duration
    n_ctrl = int(np.floor(T * scenario.control_rate_hz + 1e-9)) + 1
    if n_ctrl * sub > MAX_STEPS:
        raise BudgetError(
            scenario.source or "scenario",
            f"{T:g} s at {scenario.sim_rate_hz:g} Hz is {n_ctrl * sub:,} steps "
            f"(limit {MAX_STEPS:,}): shorten the duration (the scenario's duration, or --duration) or lower the rate",
        )
    for k, e in enumerate(scenario.events):
        if isinstance(e.point, str) and e.point == "tool-tip" and platform.tool_tip is None:
            raise TaskError(
                scenario.source or "scenario",
                f"events[{k}].point",
                f"tool-tip, but design {platform.name} has no tool_tip",
            )
    return h, sub, task.start + np.arange(n_ctrl) / scenario.control_rate_hz


def _prepare(platform: Platform, task: Task, scenario: ScenarioSpec, plant: str, g: Gains, solver: str) -> _Setup:
    """Check the run and build everything that stays fixed during it."""
    act = platform.actuation
    h, sub, t_ctrl = _steps(platform, task, scenario)
    t0 = task.start
    ref = sample_reference(platform, task, t_ctrl)
    d_e = ref.d_e
    if act.rank == 6:
        ctrl: SE3Controller | S2QController = SE3Controller(platform, g, d_e)
        controller_name = "SE(3) tracking, Eq. (20)"
    elif act.rank == 5 and act.unactuated_axis is not None:
        ctrl = S2QController(platform, g, d_e)
        controller_name = "S2Q tracking in R^3 x S^2, Eq. (37)"
    else:
        why = f"no controller for rank {act.rank} with {platform.n} quadrotors"
        raise DesignError(f"design {platform.name}", "", why)
    # Expected external wrench (feed-forward), from the task, at the desired attitude.
    rw = required_wrench(platform, task, np.clip(t_ctrl, t0, t0 + task.duration))
    G_d = np.zeros((t_ctrl.size, 6))
    G_d[:, :3] = -platform.mbar * platform.gravity * rw.R[:, 2, :]
    F_e_ff = G_d - rw.U_static
    # The task's expected external wrench is what the environment applies in the plant too
    # (scenario events add the unexpected ones).
    J_true = platform.Jbar * scenario.inertia_scale
    d = platform.d
    r_bar = (d[-1] - d[0]) / np.linalg.norm(d[-1] - d[0]) if act.rank == 5 else None
    a_ou = float(np.exp(-h / scenario.correlation_time))
    return _Setup(
        platform, task, scenario, h, sub, t_ctrl, ref, d_e, ctrl, controller_name, F_e_ff,
        bool(np.any(np.abs(F_e_ff) > 1e-12)), task.spec.external_wrench is not None,
        platform.mbar * scenario.mass_scale, J_true, np.asarray(np.linalg.inv(J_true), dtype=np.float64),
        make_allocator(platform, solver), np.random.default_rng(scenario.seed), r_bar, a_ou,
        float(np.sqrt(1 - a_ou * a_ou)),
    )  # fmt: skip


def _initial_state(c: _Setup) -> FrameState:
    """On the reference with the scenario's pose error."""
    scenario, ref, d_e = c.scenario, c.ref, c.d_e
    R = ref.R[0] @ rot_from_ypr(*scenario.initial_attitude_error)
    x_tp = ref.x[0] + scenario.initial_position_error
    w = R.T @ ref.R[0] @ ref.w[0]
    return FrameState(x_tp - R @ d_e, R, R.T @ ref.v[0] + np.cross(d_e, w), w)


def _make_plant(c: _Setup, name: str, s0: FrameState) -> Plant:
    """The true plant, reset on s0 with the actuators on the hover allocation at R_0."""
    platform, scenario = c.platform, c.scenario
    if name == "rigid":
        plant: Plant = RigidPlant(platform, c.h, c.m_true, c.J_true)
    elif name == "quadrotors":
        plant = QuadrotorsPlant(
            platform, c.h, c.m_true, c.J_true,
            scenario.low_level_bandwidth, scenario.low_level_damping, scenario.thrust_lag,
        )  # fmt: skip
    else:
        plant = MujocoLoopPlant(platform, c.h, scenario)
    hover = c.allocator.solve(platform.G(s0.R))
    plant.reset(s0, hover.Lambda if hover.feasible else NearestFeasible(platform)(platform.G(s0.R)).Lambda)
    return plant


class _Sensor:
    """Delayed, noisy measurements: the controller at t sees the state of t - delay_steps * h."""

    def __init__(self, c: _Setup, s0: FrameState) -> None:
        self.c = c
        # Measurement delay at the integration step's resolution (the initial state until that much time has passed).
        delay_steps = int(round(c.scenario.delay / c.h))
        self.hist: deque[FrameState] | None = deque([s0], maxlen=delay_steps + 1) if delay_steps else None
        self.hook = self.hist.append if self.hist is not None else None

    def measure(self, plant: Plant) -> FrameState:
        """The delayed state with the sensor noise."""
        scenario, rng = self.c.scenario, self.c.rng
        s = self.hist[0] if self.hist is not None else plant.state()
        if scenario.position_noise or scenario.attitude_noise or scenario.velocity_noise or scenario.rate_noise:
            return FrameState(
                s.x + scenario.position_noise * rng.standard_normal(3),
                s.R @ exp_so3(scenario.attitude_noise * rng.standard_normal(3)),
                s.v + scenario.velocity_noise * rng.standard_normal(3),
                s.w + scenario.rate_noise * rng.standard_normal(3),
            )
        return s


class _Environment:
    """The external wrench on the true plant: events, the task's wrench, OU disturbances, roll damping."""

    def __init__(self, c: _Setup) -> None:
        self.c = c
        sc = c.scenario
        self.dist_f = c.rng.standard_normal(3) * sc.force_std
        self.dist_t = c.rng.standard_normal(3) * sc.torque_std
        self.active = bool(
            sc.events or c.task_wrench or sc.force_std or sc.torque_std or (sc.roll_damping and c.r_bar is not None)
        )

    def wrench(self, ts: float, s: FrameState) -> FloatArray:
        """External wrench at ts [s] on state s, (6,), F_O at x_c [N, N m] (advances the OU processes)."""
        c = self.c
        platform, scenario, rng, R = c.platform, c.scenario, c.rng, s.R
        Fe = _event_wrench(platform, scenario, ts, R)
        if c.task_wrench:
            Fe += external_wrench_body(platform, c.task, R[None])[0]
        if scenario.force_std or scenario.torque_std:
            self.dist_f = c.a_ou * self.dist_f + c.b_ou * scenario.force_std * rng.standard_normal(3)
            self.dist_t = c.a_ou * self.dist_t + c.b_ou * scenario.torque_std * rng.standard_normal(3)
            Fe[:3] += R.T @ self.dist_f
            Fe[3:] += self.dist_t
        if scenario.roll_damping and c.r_bar is not None:
            Fe[3:] -= scenario.roll_damping * float(s.w @ c.r_bar) * c.r_bar
        return Fe


@dataclass
class _Log:
    """Per-control-step records (filled in place); ``on_stop``/``stop_torque`` only for plants with stop torques."""

    series: dict[str, FloatArray]
    R: FloatArray
    infeasible: NDArray[np.bool_]
    saturated: NDArray[np.bool_]
    on_stop: NDArray[np.bool_] | None = None
    stop_torque: FloatArray | None = None

    @classmethod
    def empty(cls, n_ctrl: int, n: int, stops: bool = False) -> _Log:
        """Zeroed records for ``n_ctrl`` control steps and ``n`` quadrotors."""
        series = {
            k: np.zeros(s)
            for k, s in {
                "x": (n_ctrl, 3), "x_d": (n_ctrl, 3), "ypr": (n_ctrl, 3), "ypr_d": (n_ctrl, 3), "e_x": (n_ctrl, 3),
                "e_att": (n_ctrl,), "roll": (n_ctrl,), "V": (n_ctrl,), "dissipation": (n_ctrl,),
                "U_cmd": (n_ctrl, 6), "U_applied": (n_ctrl, 6),
                "Lambda": (n_ctrl, n, 3), "thrust_use": (n_ctrl, n), "tilt": (n_ctrl, n),
            }.items()
        }  # fmt: skip
        b = np.zeros(n_ctrl, dtype=bool)
        if not stops:
            return cls(series, np.zeros((n_ctrl, 3, 3)), b, b.copy())
        return cls(
            series, np.zeros((n_ctrl, 3, 3)), b, b.copy(), np.zeros((n_ctrl, n), dtype=bool), np.zeros((n_ctrl, n))
        )

    def record(self, k: int, plant: Plant) -> None:
        """The plant's joint-stop state at step k (plants with stop torques)."""
        if self.on_stop is not None and self.stop_torque is not None:
            now = plant.stop_state()
            if now is not None:
                self.on_stop[k], self.stop_torque[k] = now


def _control_loop(c: _Setup, plant: Plant, sensor: _Sensor, env: _Environment, log: _Log,
                  progress: Callable[[float], None] | None) -> tuple[str, int]:  # fmt: skip
    """Control, allocate, log and integrate until the end, divergence or a stop; returns (status, last step)."""
    platform, scenario, ref, ctrl = c.platform, c.scenario, c.ref, c.ctrl
    n_ctrl = c.t_ctrl.size
    dt = c.sub * c.h
    wrench = env.wrench if env.active else None
    projector: NearestFeasible | None = None
    status = "completed"
    last = 0
    Lam = np.zeros((platform.n, 3))
    for k in range(n_ctrl):
        tk = c.t_ctrl[k]
        # ---- control + allocation --------------------------------------------------------------
        U, V_k, diss_k = ctrl.control(sensor.measure(plant), ref.sample(k, c.F_e_ff[k] if c.has_ff else None))
        res = c.allocator.solve(U)
        if res.feasible:
            Lam = res.Lambda
            log.saturated[k] = bool(res.active)
        else:
            log.infeasible[k] = True
            if scenario.infeasible_policy == "stop":
                status = f"stopped: infeasible command at t = {tk:.3f} s ({res.status_text})"
                break
            projector = projector or NearestFeasible(platform)
            Lam = projector(U).Lambda
        # ---- log (true state; angles are derived after the loop) -------------------------------
        st = plant.state()
        R = st.R
        s = log.series
        log.R[k] = R
        s["x"][k] = st.x + R @ c.d_e
        s["V"][k] = V_k
        s["dissipation"][k] = diss_k
        s["U_cmd"][k] = U
        s["Lambda"][k] = plant.thrust_vectors(Lam)
        log.record(k, plant)
        last = k
        ex_k = s["x"][k] - ref.x[k]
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
        plant.step(Lam, wrench, dt, tk, sensor.hook)
        if progress is not None and k % 500 == 0:
            progress(k / (n_ctrl - 1))
    return status, last
