"""Closed-loop simulation: controller + allocation at the control rate, plant at the sim rate.

``simulate(platform, task, scenario, plant)`` runs the SE(3) controller (20) on
rank-6 designs or the S2Q controller (37) on two-quadrotor rank-5 designs,
allocates each commanded wrench with the fastest valid allocator (one allocator per run),
applies the policy of :mod:`smqtool.control.saturation` when a command is
infeasible (and counts it), and drives the true plant through the
:class:`~smqtool.simulation.plants.base.Plant` interface: ``rigid`` (Eq. (4)),
``quadrotors`` (frame (4) driven by the quadrotors' actual thrust vectors,
:mod:`smqtool.simulation.plants.quadrotors`) or ``mujoco`` (the multibody model,
:mod:`smqtool.simulation.plants.mujoco_adapter`). The thrust command is held over a
control period; the plant integrates with a fixed step and takes the external
wrench (events, the task's wrench, disturbances) at the start of each step.

Measurements: the controller sees the true state ``delay`` seconds late (rounded
to integration steps) with Gaussian noise (position, attitude as a random
rotation vector, velocity, rate). Mismatch scales the TRUE total mass and
locked inertia about the CoM (the controller keeps the design's values).
Unmodelled disturbances are Ornstein-Uhlenbeck forces (F_W) and torques (F_O).

Engines
-------
``engine="compiled"`` (the default) runs the
whole loop -- sensor, controller, the allocator's kernel, the external wrench,
the integration -- in numba (:mod:`smqtool.simulation.loop.compiled`),
returning to Python only for infeasible or handed-over commands; for
``mujoco`` a Python loop around MuJoCo's steps calls compiled kernels once per
control step and once per MuJoCo step (:mod:`smqtool.simulation.loop.mujoco_compiled`).
``engine="python"`` is the readable reference loop
(:mod:`smqtool.simulation.loop.python_loop`); both give the same results to
rounding (``tests/simulation/loop/test_compiled_loop.py``).

Wall time: ``metrics.wall_time_s`` is the loop's wall time without numba's compilations
(:mod:`smqtool.simulation.loop.compile_clock`; the first run after an install compiles its
kernels inside the loop), and ``metrics.real_time_factor`` is the simulated time over it;
the compile time is ``SimulationResult.compile_time_s`` (0 when every kernel came from the cache).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from smqtool.control.se3 import Gains
from smqtool.errors import ArgumentError
from smqtool.model.platform import Platform
from smqtool.simulation.loop.compile_clock import compile_clock
from smqtool.simulation.loop.compiled import control_loop_compiled
from smqtool.simulation.loop.fault_metrics import fault_metrics, true_plant_settings
from smqtool.simulation.loop.faults import FaultRun
from smqtool.simulation.loop.mujoco_compiled import control_loop_mujoco
from smqtool.simulation.loop.python_loop import control_loop_python
from smqtool.simulation.loop.records import derive_angles, run_metrics
from smqtool.simulation.loop.run_setup import MAX_STEPS, Log, Setup, initial_state, make_plant, prepare
from smqtool.simulation.plants.base import Plant, RigidPlant
from smqtool.simulation.plants.mujoco_adapter import MujocoLoopPlant
from smqtool.simulation.plants.mujoco_plant import import_mujoco
from smqtool.simulation.result import Metrics, SimStatus, SimulationResult, TimeSeries
from smqtool.simulation.scenario.spec import ScenarioSpec
from smqtool.trajectory.tasks.task import Task

__all__ = ["ENGINES", "MAX_STEPS", "PLANTS", "simulate", "gains_for"]

PLANTS = ("rigid", "quadrotors", "mujoco")
#: Loop implementations (module docstring).
ENGINES = ("compiled", "python")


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


def _derive(c: Setup, fr: FaultRun | None, log: Log, plant: str, m: int) -> None:
    """The derived series of the first m steps (angles, actuator use), the delivered thrust with faults."""
    if fr is not None and plant != "mujoco":
        fr.delivered_log(log.series["Lambda"], m)
    derive_angles(log.series, log.R[:m], c.ref.R[:m], c.ref.x[:m], c.r_bar, c.platform, m)
    if fr is not None:  # a quadrotor giving no thrust (below 1e-9 N) has no thrust vector: its tilt is logged as 0
        log.series["tilt"][:m][np.linalg.norm(log.series["Lambda"][:m], axis=2) < 1e-9] = 0.0


def _fault_run(c: Setup, true_plant: Plant) -> FaultRun | None:
    """The run's fault state (None without faults, payload or thrust scale); the MuJoCo plant's thrust scale set."""
    fr = c.fault_run(isinstance(true_plant, MujocoLoopPlant))
    if fr is not None and isinstance(true_plant, MujocoLoopPlant):
        true_plant.sim.set_thrust_fraction(fr.eff)  # the thrust scale, from the start
    return fr


def _with_faults(
    metrics: Metrics, platform: Platform, scenario: ScenarioSpec, fr: FaultRun, series: TimeSeries, status: str
) -> Metrics:
    """The metrics with the ``faults`` block and the true plant's settings (payload, thrust scale)."""
    settings = dict(metrics.settings)
    extra = true_plant_settings(scenario)
    if extra is not None:
        settings["true_plant"] = extra
    faults = None
    if scenario.faults:
        faults = fault_metrics(platform, scenario, fr, series, status)
        if fr.note:
            faults["note"] = fr.note
    reason = metrics.reason
    if faults is not None and faults["recovery"] == "lost" and metrics.status == SimStatus.DIVERGED:
        reason = f"{reason}: lost, {faults['reason'].split(': ', 1)[-1]}"
    return replace(metrics, settings=settings, faults=faults, reason=reason)


def simulate(
    platform: Platform,
    task: Task,
    scenario: ScenarioSpec,
    plant: str = "rigid",
    gains: Gains | None = None,
    solver: str = "auto",
    progress: Callable[[float], None] | None = None,
    engine: str = "compiled",
) -> SimulationResult:
    """Run one closed-loop simulation.

    Parameters
    ----------
    platform : Platform
        The design (the controller's model; the true plant applies the scenario's mismatch).
    task : Task
    scenario : ScenarioSpec
    plant : {'rigid', 'quadrotors', 'mujoco'}
        ``mujoco``: :class:`~smqtool.simulation.plants.mujoco_adapter.MujocoLoopPlant` (needs the mujoco package).
    gains : Gains, optional
        Overrides the scenario's gains.
    solver : str
        Allocation solver (see :func:`smqtool.allocation.batch.make_allocator`).
    progress : callable, optional
        Called with the fraction done (0..1) now and then.
    engine : {'compiled', 'python'}
        The loop implementation (module docstring).

    Returns
    -------
    SimulationResult
        Also when the run diverges or meets an infeasible command under the
        ``stop`` policy: ``metrics.status`` says so and the series end there.
    """
    if plant not in PLANTS:
        raise ArgumentError("--plant", f"unknown plant {plant!r} (one of: {', '.join(PLANTS)})")
    if engine not in ENGINES:
        raise ArgumentError("engine", f"unknown engine {engine!r} (one of: {', '.join(ENGINES)})")
    if plant == "mujoco":
        import_mujoco()  # fails early, naming the package, without it
    g = gains_for(scenario, task, gains)
    c = prepare(platform, task, scenario, plant, g, solver)
    s0 = initial_state(c)
    true_plant = make_plant(c, plant, s0)
    log = Log.empty(c.t_ctrl.size, platform.n, plant == "mujoco")
    fr = _fault_run(c, true_plant)
    wall0 = time.perf_counter()
    with compile_clock() as compiling:
        if engine == "compiled" and isinstance(true_plant, RigidPlant):
            status, last = control_loop_compiled(c, true_plant, s0, log, progress, fr)
        elif engine == "compiled" and isinstance(true_plant, MujocoLoopPlant):
            status, last = control_loop_mujoco(c, true_plant, s0, log, progress, fr)
        else:
            status, last = control_loop_python(c, true_plant, s0, log, progress, fr)
        m = last + 1
        _derive(c, fr, log, plant, m)
    compile_s = min(compiling.seconds, time.perf_counter() - wall0)
    wall = time.perf_counter() - wall0 - compile_s  # the simulation's own wall time
    if progress is not None:
        progress(1.0)
    failed, detected = fr.series(m) if fr is not None and scenario.faults else (None, None)
    series = TimeSeries(
        t=c.t_ctrl[:m],
        failed=failed,
        detected=detected,
        infeasible=log.infeasible[:m],
        saturated=log.saturated[:m],
        on_stop=log.on_stop[:m] if log.on_stop is not None else None,
        stop_torque=log.stop_torque[:m] if log.stop_torque is not None else None,
        **{k: v[:m] for k, v in log.series.items()},
    )
    stops = true_plant.joint_stops()
    metrics = run_metrics(platform, task, scenario, plant, c.controller_name, status, series, stops, wall, g)
    if fr is not None:
        metrics = _with_faults(metrics, platform, scenario, fr, series, status)
    names = tuple(q.name for q in platform.quadrotors)
    return SimulationResult(series=series, metrics=metrics, quadrotor_names=names, compile_time_s=compile_s)
