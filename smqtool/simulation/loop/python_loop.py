"""The closed loop in plain Python: the readable reference implementation (``simulate(..., engine="python")``).

Per control step: measure (delayed, noisy), control, allocate (the infeasibility
policy of :class:`~smqtool.simulation.loop.run_setup.Policy`), log the true state, check
for divergence, then let the plant integrate one control period with the
command held, asking :class:`Environment` for the external wrench at each of
its steps and feeding :class:`Sensor`'s delay buffer after each. The compiled
loop (:mod:`smqtool.simulation.loop.compiled`) does the same maths; tests
check the two agree.

Random numbers come from the run's generator in this order: the two initial
OU states (3 + 3 normals, always), then per control step 12 measurement
normals (position, attitude, velocity, rate; only with some sensor noise) and
per integration step 6 OU normals (force, torque; only with a disturbance std).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from smqtool.control.signals import FrameState
from smqtool.geometry.so3 import exp_so3
from smqtool.model.platform import Platform
from smqtool.simulation.loop.faults import LOST_POSITION_M, FaultRun
from smqtool.simulation.loop.run_setup import (
    DIVERGE_ATTITUDE_RAD,
    DIVERGE_POSITION_M,
    Log,
    Policy,
    Setup,
    hover_command,
)  # fmt: skip
from smqtool.simulation.plants.base import Plant, RigidPlant
from smqtool.simulation.plants.mujoco_adapter import MujocoLoopPlant
from smqtool.simulation.scenario.spec import EventSpec, ScenarioSpec
from smqtool.trajectory.inverse_dynamics import external_wrench_body

FloatArray = NDArray[np.float64]

__all__ = ["Environment", "Sensor", "apply_faults", "control_loop_python", "event_wrench"]


def event_wrench(platform: Platform, scenario: ScenarioSpec, t: float, R: FloatArray) -> FloatArray:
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


class Sensor:
    """Delayed, noisy measurements: the controller at t sees the state of t - delay_steps * h."""

    def __init__(self, c: Setup, s0: FrameState) -> None:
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


class Environment:
    """The external wrench on the true plant: events, the task's wrench, OU disturbances, roll damping."""

    def __init__(self, c: Setup) -> None:
        self.c = c
        sc = c.scenario
        #: the scenario whose events act (the payload's moment and stuck quadrotors' wrenches added)
        self.events_scenario = c.env_scenario
        self.dist_f = c.rng.standard_normal(3) * sc.force_std
        self.dist_t = c.rng.standard_normal(3) * sc.torque_std
        damped = bool(sc.roll_damping and c.r_bar is not None)
        self.active = bool(c.env_scenario.events or c.task_wrench or sc.force_std or sc.torque_std or damped)

    def wrench(self, ts: float, s: FrameState) -> FloatArray:
        """External wrench at ts [s] on state s, (6,), F_O at x_c [N, N m] (advances the OU processes)."""
        c = self.c
        platform, scenario, rng, R = c.platform, c.scenario, c.rng, s.R
        Fe = event_wrench(platform, self.events_scenario, ts, R)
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

    def add_events(self, events: tuple[EventSpec, ...]) -> None:
        """Events acting from now on as well (the wrenches of stuck quadrotors)."""
        self.events_scenario = replace(self.c.env_scenario, events=self.c.env_scenario.events + events)
        self.active = True


def apply_faults(fr: FaultRun, k: int, prev: FloatArray, plant: Plant, env: Environment, policy: Policy) -> None:
    """The fault changes of control step k (command of step k - 1: prev (n, 3)) on the plant, environment, policy.

    k = -1: the start (the thrust scale).
    """
    plant_changed, alloc_changed = fr.apply(k, prev) if k >= 0 else (True, False)
    if plant_changed:
        if isinstance(plant, MujocoLoopPlant):
            plant.sim.set_thrust_fraction(fr.eff)
        elif isinstance(plant, RigidPlant):
            plant.set_thrust_mapping(fr.thrust_mapping(fr.platform.B))
            if fr.events:
                env.add_events(fr.events)
    if alloc_changed and fr.allocator is not None:
        policy.use(fr.allocator)


def control_loop_python(
    c: Setup,
    plant: Plant,
    s0: FrameState,
    log: Log,
    progress: Callable[[float], None] | None,
    fr: FaultRun | None = None,
) -> tuple[str, int]:
    """Control, allocate, log and integrate until the end, divergence or a stop; returns (status, last step).

    Parameters
    ----------
    c : Setup
    plant : Plant
        Reset on s0.
    s0 : FrameState
        The initial state (the delay buffer's first entry).
    log : Log
        Filled in place.
    progress : callable, optional
        Called with the fraction done now and then.
    fr : FaultRun, optional
        The run's faults, payload and thrust scale (:meth:`Setup.fault_run`); None: none.
    """
    sensor = Sensor(c, s0)
    env = Environment(c)
    ref, ctrl = c.ref, c.ctrl
    n_ctrl = c.t_ctrl.size
    dt = c.sub * c.h
    wrench = env.wrench if env.active else None
    policy = Policy(c)
    status = "completed"
    last = 0
    pos_lim = DIVERGE_POSITION_M
    if fr is not None:
        prev = hover_command(c, s0)
        apply_faults(fr, -1, prev, plant, env, policy)  # the thrust scale, from the start
    for k in range(n_ctrl):
        tk = c.t_ctrl[k]
        if fr is not None and fr.due(k):
            apply_faults(fr, k, prev, plant, env, policy)
            wrench = env.wrench if env.active else None
            pos_lim = LOST_POSITION_M if fr.armed else pos_lim
        # ---- control + allocation (the policy decides on infeasible commands) ------------------
        U, V_k, diss_k = ctrl.control(sensor.measure(plant), ref.sample(k, c.F_e_ff[k] if c.has_ff else None))
        Lam, stop = policy(k, U, log)
        if Lam is None:
            status = stop
            break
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
            or ex_k @ ex_k > pos_lim**2
            or np.trace(ref.R[k].T @ R) < 1.0 + 2.0 * np.cos(DIVERGE_ATTITUDE_RAD)
        ):
            status = f"diverged at t = {tk:.3f} s"
            break
        if k == n_ctrl - 1:
            break
        # ---- plant: `sub` integration steps with the command held ------------------------------
        if fr is not None:
            prev = Lam
            if fr.mujoco:
                Lam = fr.delivered(Lam)
        plant.step(Lam, wrench, dt, tk, sensor.hook)
        if progress is not None and k % 500 == 0:
            progress(k / (n_ctrl - 1))
    return status, last
