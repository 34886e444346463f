"""Benchmark: exact time-optimal retiming (ours) vs toppra on inner/outer polytopes of 𝒰.

Run: pytest tests/benchmarks/bench_topp.py -o addopts="" -s
Target: 200-point grid on s3q-rectangle-aggressive under 5 s. Ratios are against the uniform
time scaling duration and toppra's run time measured in the same run.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from smqtool.io.loader import load_design
from smqtool.trajectory.tasks.task import load_task
from smqtool.trajectory.time_scaling import time_scale
from smqtool.trajectory.topp.path_dynamics import geometric_path
from smqtool.trajectory.topp.reachability import time_optimal
from smqtool.trajectory.topp.toppra_compare import run_toppra, wrench_polytopes


@pytest.mark.parametrize("task", ["s3q-rectangle-aggressive", "s3q-rectangle"])
def test_bench_topp(task: str) -> None:
    pytest.importorskip("toppra")
    pl = load_design("s3q-prototype").platform
    tk = load_task(task)
    path = geometric_path(tk)
    t0 = time.perf_counter()
    ours = time_optimal(pl, path, grid=200, mvc=False)
    t_ours = time.perf_counter() - t0
    uni_grid = np.linspace(0.0, 1.0, 201)  # shared with toppra, which cannot evaluate one-sided at the knots
    t0 = time.perf_counter()
    same = time_optimal(pl, path, grid=uni_grid, mvc=False)
    t_same = time.perf_counter() - t0
    ts = time_scale(pl, tk, samples=1001)
    uniform = ts.alpha * tk.duration
    rows = [
        (f"ours, grid 200 + curvature knots ({ours.s.size} pts)", ours.duration, t_ours, "-"),
        ("ours, uniform 201-point grid", same.duration, t_same, "-"),
    ]
    for m in (100, 200):
        tb = time.perf_counter()
        P = wrench_polytopes(pl, m)
        t_build = time.perf_counter() - tb
        for name, H in (("inner", P.inner), ("outer", P.outer)):
            try:
                r = run_toppra(pl, path, uni_grid, H)
                rows.append((f"toppra {name} ({m} dirs, {H.shape[0]} rows)", r.duration, r.runtime, f"{t_build:.2f}"))
            except Exception as exc:  # report, do not hide
                rows.append((f"toppra {name} ({m} dirs) FAILED: {exc}", float("nan"), float("nan"), f"{t_build:.2f}"))
    print(
        f"\n{task} on s3q-prototype, grid 200 ({ours.solves} SOCPs); uniform time scaling {uniform:.4f} s "
        f"(alpha {ts.alpha:.5f}); time-optimal / uniform = {ours.duration / uniform:.4f}"
    )
    print(f"{'method':48s} {'duration s':>11s} {'run s':>8s} {'polytope build s':>17s}")
    for name, d, rt, b in rows:
        print(f"{name:48s} {d:11.4f} {rt:8.3f} {b:>17s}")
    assert t_ours < 5.0
    assert ours.duration <= uniform
    for name, d, _, _ in rows[2:]:  # same grid: outer <= ours <= inner (toppra failures are printed, not asserted)
        if np.isfinite(d):
            assert (d >= same.duration * (1 - 1e-3)) if "inner" in name else (d <= same.duration * (1 + 1e-3))
