"""Benchmark: closed-loop simulation speed (issue 5). Run with

    python -m pytest tests/benchmarks/bench_simulate.py -o addopts="" -s

A 20 s S3Q rectangle with the rigid plant at 1 kHz (control + allocation at
500 Hz) must run at least 20x faster than real time. The baseline in the same
run is the identical simulation with the reference cvxpy + Clarabel allocator
(``solver='socp'``, a parametrised problem re-solved per control step).
"""

import time

import numpy as np

from smqtool.design import load_design
from smqtool.simulation import simulate
from smqtool.simulation.spec import ScenarioSpec
from smqtool.trajectory.task import load_task


def test_rigid_s3q_rectangle_real_time_factor():
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    sc = ScenarioSpec(duration=20.0, sim_rate_hz=1000.0, control_rate_hz=500.0)
    simulate(p, task, ScenarioSpec(duration=0.5))  # JIT warm-up (numba caches across runs)
    walls = []
    for _ in range(3):
        t0 = time.perf_counter()
        r = simulate(p, task, sc)
        walls.append(time.perf_counter() - t0)
    fast = min(walls)
    t0 = time.perf_counter()
    base = simulate(p, task, ScenarioSpec(duration=4.0, sim_rate_hz=1000.0, control_rate_hz=500.0), solver="socp")
    base_wall = (time.perf_counter() - t0) * 20.0 / 4.0  # scaled to 20 s
    rtf = 20.0 / fast
    q0 = time.perf_counter()
    simulate(p, task, ScenarioSpec(duration=4.0), plant="quadrotors")
    q_rtf = 4.0 / (time.perf_counter() - q0)
    print(
        f"\n20 s S3Q rectangle, rigid plant, 1 kHz sim / 500 Hz control:"
        f"\n  auto allocator (barrier): best of 3 = {fast:.3f} s wall, real-time factor {rtf:.1f}"
        f"\n  baseline cvxpy+Clarabel allocator: {base_wall:.2f} s wall (from 4 s), "
        f"real-time factor {20 / base_wall:.1f}"
        f"\n  ratio baseline / ours = {base_wall / fast:.1f}x"
        f"\n  quadrotors plant (auto allocator): real-time factor {q_rtf:.1f}"
    )
    assert r.metrics.status == "completed" and base.metrics.status == "completed"
    assert np.isfinite(rtf) and rtf >= 20.0
