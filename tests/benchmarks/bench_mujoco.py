"""Benchmark: MuJoCo plant speed with the compiled attitude loops. Run with

    python -m pytest tests/benchmarks/bench_mujoco.py -o addopts="" -s

For each design, in the same run: MuJoCo's bare ``mj_step`` (constant controls,
no Python work between steps) as the baseline, and :meth:`MujocoPlant.advance`
(``mj_step1`` -> compiled attitude loops -> ``mj_step2`` per step). Reported:
steps per second and microseconds per step (wall, best of 5 repeats), the ratio
plant / bare, and process CPU time (``time.process_time``) of the timed loops.
"""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from smqtool.io.loader import load_design

mujoco = pytest.importorskip("mujoco")

from smqtool.simulation import simulate  # noqa: E402
from smqtool.simulation.kernels.mujoco_controls import attitude_controls  # noqa: E402
from smqtool.simulation.plants.mujoco_adapter import MujocoLoopPlant  # noqa: E402
from smqtool.simulation.plants.mujoco_plant import MujocoPlant  # noqa: E402
from smqtool.simulation.scenario.reader import load_scenario  # noqa: E402
from smqtool.simulation.scenario.spec import ScenarioSpec  # noqa: E402
from smqtool.trajectory.tasks.task import load_task  # noqa: E402

STEPS = 20_000
REPEATS = 5


def _best(fn) -> tuple[float, float]:
    """(best wall time, total CPU time) over REPEATS calls of fn()."""
    walls = []
    c0 = time.process_time()
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t0)
    return min(walls), time.process_time() - c0


@pytest.mark.parametrize("name", ["s2q-prototype", "s3q-prototype", "s6q-hexagon"])
def test_mujoco_plant_steps_per_second(name):
    p = load_design(name).platform
    plant = MujocoPlant(p, thrust_lag=0.02)
    m, d = plant.model, plant.data
    plant.advance(10)  # JIT warm-up

    def bare() -> None:
        plant.reset()
        for _ in range(STEPS):
            mujoco.mj_step(m, d)

    def ours() -> None:
        plant.reset()
        plant.advance(STEPS)

    def kernel_only() -> None:
        args = (d.xmat, d.cvel, d.ctrl, d.xfrc_applied, plant._ids, plant._frame, plant._L, plant._lam_bar,
                plant._J, plant._gains, plant._wrench, plant._x_c)  # fmt: skip
        for _ in range(STEPS):
            attitude_controls(*args)

    wb, cb = _best(bare)
    wo, co = _best(ours)
    wk, ck = _best(kernel_only)
    s = plant.state()
    print(
        f"\n{name} ({p.n} quadrotors, nv={m.nv}), {STEPS} steps x {REPEATS}:"
        f"\n  bare mj_step:            {STEPS / wb:10.0f} steps/s  {1e6 * wb / STEPS:6.2f} us/step  CPU {cb:.3f} s"
        f"\n  plant (step1+loop+step2): {STEPS / wo:9.0f} steps/s  {1e6 * wo / STEPS:6.2f} us/step  CPU {co:.3f} s"
        f"\n  attitude-loop call alone: {1e6 * wk / STEPS:6.2f} us/call  CPU {ck:.3f} s"
        f"\n  ratio plant / bare = {wo / wb:.2f}x;  real-time factor at 1 kHz = {STEPS * plant.timestep / wo:.0f}"
    )
    assert np.all(np.isfinite(s.frame.x)) and np.linalg.norm(s.frame.x) < 1e-6  # still hovering at the origin
    assert wo / wb < 4.0


def test_mujoco_closed_loop_vs_rigid():
    """Closed loop (issue 11): 20 s S3Q rectangle at 1 kHz sim / 500 Hz control, rigid vs mujoco plant, same run.

    The mujoco plant runs the reference loop (``engine="python"``) here, whose plant ``step`` is timed
    (``test_mujoco_fast_loop_vs_python_loop`` times the fast loop, which has the >= 50x target).
    Reported: closed-loop wall (best of 3) and real-time factor of each plant, their ratio, the time
    spent inside the mujoco plant's ``step`` alone (wall and CPU), and process CPU time.
    """
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    sc = ScenarioSpec(duration=20.0, sim_rate_hz=1000.0, control_rate_hz=500.0)
    simulate(p, task, ScenarioSpec(duration=0.5), plant="mujoco")  # warm-up (numba, MuJoCo)
    inner = [0.0, 0.0]  # wall, CPU inside MujocoLoopPlant.step [s]
    step = MujocoLoopPlant.step

    def timed(self, *a, **k):  # type: ignore[no-untyped-def]
        t0, c0 = time.perf_counter(), time.process_time()
        step(self, *a, **k)
        inner[0] += time.perf_counter() - t0
        inner[1] += time.process_time() - c0

    out = {}
    for plant in ("rigid", "mujoco"):
        walls = []
        c0 = time.process_time()
        for _ in range(3):
            inner[0] = inner[1] = 0.0
            MujocoLoopPlant.step = timed  # type: ignore[method-assign]
            try:
                t0 = time.perf_counter()
                r = simulate(p, task, sc, plant=plant, engine="python" if plant == "mujoco" else "compiled")
                walls.append((time.perf_counter() - t0, inner[0], inner[1]))
            finally:
                MujocoLoopPlant.step = step  # type: ignore[method-assign]
            assert r.metrics.completed
        out[plant] = (min(walls), time.process_time() - c0)
    (wr, _, _), cr = out["rigid"]
    (wm, wstep, cstep), cm = out["mujoco"]
    print(
        f"\n20 s S3Q rectangle, closed loop, 1 kHz sim / 500 Hz control (best of 3):"
        f"\n  rigid plant:  {wr:.3f} s wall, real-time factor {20 / wr:.1f}  (CPU {cr:.2f} s for 3 runs)"
        f"\n  mujoco plant: {wm:.3f} s wall, real-time factor {20 / wm:.1f}  (CPU {cm:.2f} s for 3 runs)"
        f"\n  ratio mujoco / rigid closed-loop wall = {wm / wr:.2f}x"
        f"\n  inside MujocoLoopPlant.step: {wstep:.3f} s wall (plant real-time factor {20 / wstep:.0f}), "
        f"{cstep:.3f} s CPU (real-time factor {20 / cstep:.0f})"
    )
    assert 0.0 < wstep < wm  # the plant's share of the reference loop


def test_mujoco_fast_loop_vs_python_loop():
    """Issue 11: ``smqtool simulate s3q-prototype s3q-rectangle --scenario s3q-rectangle-lab --plant mujoco``.

    The 24 s scenario (1 kHz sim / 500 Hz control, 25 ms delay, sensor noise, OU gusts, mismatch) through
    the reference loop (``engine="python"``) and the fast loop (``engine="compiled"``, the default), warm,
    in the same run. Reported per engine: wall (best of 3) and CPU time (``time.process_time``, mean of 3)
    with their real-time factors, the ratio python / compiled, and the load average. The target is
    >= 50x real time in CPU time (the machine is shared, so wall time is not the loop's alone).
    """
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    sc = load_scenario("s3q-rectangle-lab")
    T = float(sc.duration)
    for engine in ("python", "compiled"):  # warm-up (numba compile or cache load, MuJoCo)
        simulate(p, task, ScenarioSpec(duration=0.5), plant="mujoco", engine=engine)
    out = {}
    for engine in ("python", "compiled"):
        walls, cpus = [], []
        for _ in range(3):
            t0, c0 = time.perf_counter(), time.process_time()
            r = simulate(p, task, sc, plant="mujoco", engine=engine)
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
            assert r.metrics.completed and r.series.t.size == 12001
        out[engine] = (min(walls), sum(cpus) / len(cpus))
    (wp, cp), (wc, cc) = out["python"], out["compiled"]
    load = os.getloadavg()
    print(
        f"\n{T:g} s S3Q rectangle lab, mujoco plant, closed loop (wall best of 3, CPU mean of 3), "
        f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}:"
        f"\n  python loop:   {wp:.3f} s wall (real-time factor {T / wp:.1f}), {cp:.3f} s CPU ({T / cp:.1f})"
        f"\n  compiled loop: {wc:.3f} s wall (real-time factor {T / wc:.1f}), {cc:.3f} s CPU ({T / cc:.1f})"
        f"\n  ratio python / compiled: {wp / wc:.2f}x wall, {cp / cc:.2f}x CPU"
    )
    assert T / cc >= 50.0
