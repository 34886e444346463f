"""What stays fixed during one closed-loop run, and what both loops share (records, the infeasibility policy).

Used by :func:`smqtool.simulation.loop.runner.simulate` and its two loops, the readable
reference (:mod:`smqtool.simulation.loop.python_loop`) and the compiled one
(:mod:`smqtool.simulation.loop.compiled`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation.batch import Allocator, make_allocator
from smqtool.control.reference import Reference, sample_reference
from smqtool.control.s2q import S2QController
from smqtool.control.saturation import NearestFeasible
from smqtool.control.se3 import Gains, SE3Controller
from smqtool.control.signals import FrameState
from smqtool.errors import ArgumentError, BudgetError, DesignError, TaskError
from smqtool.geometry.so3 import rot_from_ypr
from smqtool.model.platform import Platform
from smqtool.simulation.loop.faults import (
    FaultPlan,
    FaultRun,
    ReducedAllocator,
    fault_plan,
    payload_events,
    payload_mass_properties,
)  # fmt: skip
from smqtool.simulation.plants.base import Plant, QuadrotorsPlant, RigidPlant
from smqtool.simulation.plants.mujoco_adapter import MujocoLoopPlant
from smqtool.simulation.scenario.reader import check_faults
from smqtool.simulation.scenario.spec import ScenarioSpec
from smqtool.trajectory.inverse_dynamics import required_wrench
from smqtool.trajectory.tasks.task import Task

FloatArray = NDArray[np.float64]

__all__ = [
    "DIVERGE_ATTITUDE_RAD", "DIVERGE_POSITION_M", "MAX_STEPS", "Log", "Policy", "Setup", "initial_state",
    "hover_command", "make_plant", "prepare",
]  # fmt: skip

#: Largest number of integration steps a run may ask for (memory guard).
MAX_STEPS = 20_000_000
#: A run stops as diverged past these errors.
DIVERGE_POSITION_M = 20.0
DIVERGE_ATTITUDE_RAD = np.radians(170.0)


@dataclass(frozen=True)
class Setup:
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
    allocator: Allocator
    rng: np.random.Generator
    r_bar: FloatArray | None
    a_ou: float
    b_ou: float
    #: when faults act and are detected (:mod:`smqtool.simulation.loop.faults`)
    faults: FaultPlan
    #: the scenario the true plant's environment reads: its events, with the payload's moment (rigid/quadrotors)
    env_scenario: ScenarioSpec
    solver: str = "auto"

    def fault_run(self, mujoco: bool) -> FaultRun | None:
        """A fresh :class:`~smqtool.simulation.loop.faults.FaultRun` for one loop, None without faults."""
        if not self.faults.active:
            return None
        return FaultRun(self.platform, self.scenario, self.faults, self.t_ctrl, self.solver, mujoco)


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
    # a fault after the task's end is a bad entry; after a shorter run's end (a scenario's or --duration's) it is
    # not reached (the metrics say so)
    end = task.start + task.duration if scenario.duration is None else None
    check_faults(scenario.faults, platform.n, end, scenario.source or "scenario")
    for k, e in enumerate(scenario.events):
        if isinstance(e.point, str) and e.point == "tool-tip" and platform.tool_tip is None:
            raise TaskError(
                scenario.source or "scenario",
                f"events[{k}].point",
                f"tool-tip, but design {platform.name} has no tool_tip",
            )
    return h, sub, task.start + np.arange(n_ctrl) / scenario.control_rate_hz


def prepare(platform: Platform, task: Task, scenario: ScenarioSpec, plant: str, g: Gains, solver: str) -> Setup:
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
    m_true, J_true = payload_mass_properties(
        platform, scenario, platform.mbar * scenario.mass_scale, platform.Jbar * scenario.inertia_scale
    )
    extra = payload_events(platform, scenario) if plant != "mujoco" else ()
    d = platform.d
    r_bar = (d[-1] - d[0]) / np.linalg.norm(d[-1] - d[0]) if act.rank == 5 else None
    a_ou = float(np.exp(-h / scenario.correlation_time))
    return Setup(
        platform=platform,
        task=task,
        scenario=scenario,
        h=h,
        sub=sub,
        t_ctrl=t_ctrl,
        ref=ref,
        d_e=d_e,
        ctrl=ctrl,
        controller_name=controller_name,
        F_e_ff=F_e_ff,
        has_ff=bool(np.any(np.abs(F_e_ff) > 1e-12)),
        task_wrench=task.spec.external_wrench is not None,
        m_true=m_true,
        J_true=J_true,
        allocator=make_allocator(platform, solver),
        rng=np.random.default_rng(scenario.seed),
        r_bar=r_bar,
        a_ou=a_ou,
        b_ou=float(np.sqrt(1 - a_ou * a_ou)),
        faults=fault_plan(platform, scenario, t_ctrl, scenario.control_rate_hz),
        env_scenario=replace(scenario, events=scenario.events + extra) if extra else scenario,
        solver=solver,
    )


def initial_state(c: Setup) -> FrameState:
    """On the reference with the scenario's pose error."""
    scenario, ref, d_e = c.scenario, c.ref, c.d_e
    R = ref.R[0] @ rot_from_ypr(*scenario.initial_attitude_error)
    x_tp = ref.x[0] + scenario.initial_position_error
    w = R.T @ ref.R[0] @ ref.w[0]
    return FrameState(x_tp - R @ d_e, R, R.T @ ref.v[0] + np.cross(d_e, w), w)


def make_plant(c: Setup, name: str, s0: FrameState) -> Plant:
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
    plant.reset(s0, hover_command(c, s0))
    return plant


def hover_command(c: Setup, s0: FrameState) -> FloatArray:
    """The thrust vectors (n, 3), F_O [N], the plant starts on: the allocation of the hover wrench at R_0."""
    platform = c.platform
    hover = c.allocator.solve(platform.G(s0.R))
    return hover.Lambda if hover.feasible else NearestFeasible(platform)(platform.G(s0.R)).Lambda


@dataclass
class Log:
    """Per-control-step records (filled in place); ``on_stop``/``stop_torque`` only for plants with stop torques."""

    series: dict[str, FloatArray]
    R: FloatArray
    infeasible: NDArray[np.bool_]
    saturated: NDArray[np.bool_]
    on_stop: NDArray[np.bool_] | None = None
    stop_torque: FloatArray | None = None

    @classmethod
    def empty(cls, n_ctrl: int, n: int, stops: bool = False) -> Log:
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


class Policy:
    """The allocation of one command and what happens when it is infeasible (``scenario.infeasible_policy``).

    ``nearest``: the nearest feasible wrench's allocation (:class:`~smqtool.control.saturation.NearestFeasible`,
    built on first use); ``stop``: the run ends there. Both loops call it the same way. After a fault's
    detection, :meth:`use` switches it to the allocator of the platform the controller then believes in.
    """

    def __init__(self, c: Setup) -> None:
        self.c = c
        self.allocator: Allocator = c.allocator
        self.platform = c.platform
        self._reduced: ReducedAllocator | None = None
        self._projector: NearestFeasible | None = None

    def use(self, reduced: ReducedAllocator) -> None:
        """Allocate on ``reduced``'s platform from now on (its rows expanded to the design's n)."""
        self.allocator, self.platform, self._reduced, self._projector = reduced, reduced.platform, reduced, None

    def __call__(self, k: int, U: FloatArray, log: Log) -> tuple[FloatArray | None, str]:
        """(Lambda (n, 3) [N], "") for command U (6,) at step k, or (None, the stop status); marks ``log``."""
        c = self.c
        res = self.allocator.solve(U)
        if res.feasible:
            log.saturated[k] = bool(res.active)
            return self._rows(res.Lambda), ""
        log.infeasible[k] = True
        if c.scenario.infeasible_policy == "stop":
            return None, f"stopped: infeasible command at t = {c.t_ctrl[k]:.3f} s ({res.status_text})"
        self._projector = self._projector or NearestFeasible(self.platform)
        left = U if self._reduced is None else self._reduced.adjust(U)
        return self._rows(self._projector(left).Lambda), ""

    def _rows(self, L: FloatArray) -> FloatArray:
        return L if self._reduced is None else self._reduced.expand(L)
