"""Benchmark: certification of a 10,000-sample task (target < 1 s) vs a per-sample cvxpy loop.

Run with ``pytest tests/benchmarks/bench_certify.py -o addopts="" -s``. The
baseline (the reference SOCP, cvxpy + Clarabel with a parametrised problem,
one solve per sample) is timed in the same run on a subset of the samples and
extrapolated per sample; the ratio is per wrench.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from smqtool.allocation.socp import SocpAllocator
from smqtool.design import load_design
from smqtool.trajectory.certify import certify
from smqtool.trajectory.inverse_dynamics import required_wrench
from smqtool.trajectory.task import load_task

M = 10_000
BASELINE_SUBSET = 300
TARGET_S = 1.0


@pytest.mark.parametrize(("design", "task"), [("s3q-prototype", "s3q-rectangle"), ("s2q-prototype", "s2q-circle")])
def test_certify_10000_samples_under_one_second(design, task):
    p = load_design(design).platform
    tk = load_task(task)
    certify(p, tk, samples=200)  # warm-up: numba compilation and caches are not part of the figure
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        c = certify(p, tk, samples=M)
        best = min(best, time.perf_counter() - t0)
    assert c.certified and c.t.size == M
    t0 = time.perf_counter()
    W = required_wrench(p, tk, tk.times(samples=M))
    t_id = time.perf_counter() - t0
    ref = SocpAllocator(p)
    idx = np.linspace(0, M - 1, BASELINE_SUBSET).astype(int)
    ref.solve(W.U[0])
    t0 = time.perf_counter()
    for k in idx:
        assert ref.solve(W.U[k]).feasible
    per_ref = (time.perf_counter() - t0) / BASELINE_SUBSET
    per_cert = best / M
    print(
        f"\n[bench_certify] {task} on {design}: {M} samples certified in {best * 1e3:.1f} ms "
        f"(inverse dynamics {t_id * 1e3:.1f} ms; solver {c.allocation.solver}); "
        f"{per_cert * 1e6:.2f} us/sample vs per-sample cvxpy+Clarabel {per_ref * 1e6:.0f} us/sample "
        f"(est. {per_ref * M:.1f} s for all {M}) -> ratio {per_ref / per_cert:.0f}x"
    )
    assert best < TARGET_S, f"certification of {M} samples took {best:.3f} s (target {TARGET_S} s)"
