"""Benchmarks: certification of a 10,000-sample task (target < 1 s) vs a per-sample cvxpy loop; time scaling.

Run with ``pytest tests/benchmarks/bench_certify.py -o addopts="" -s``. The
baseline (the reference SOCP, cvxpy + Clarabel with a parametrised problem,
one solve per sample) is timed in the same run on a subset of the samples and
extrapolated per sample; the ratio is per wrench. ``time_scale`` (100 Hz) is
timed with the ray-based search against the reference bisection in the same run.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.io import load_design
from smqtool.trajectory.certify import certify
from smqtool.trajectory.inverse_dynamics import required_wrench
from smqtool.trajectory.tasks.task import load_task
from smqtool.trajectory.time_scaling import METHODS, _time_scale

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


TS_TARGET_S = 0.15  # CPU per time_scale call, s3q-rectangle at 100 Hz (warm)
TS_RATIO = 5.0


@pytest.mark.parametrize(
    ("design", "task"),
    [("s3q-prototype", "s3q-rectangle"), ("s3q-prototype", "s3q-figure-eight"), ("s2q-prototype", "s2q-circle")],
)
def test_time_scale_by_rays_vs_bisection(design, task):
    """time_scale at 100 Hz: ray-based min beta_max vs the reference global bisection, same run, CPU time."""
    p = load_design(design).platform
    tk = load_task(task)
    cpu = {}
    res = {}
    for method in METHODS:
        _time_scale(p, tk, None, 100.0, "auto", method)  # warm-up (numba compilation, caches)
        best = np.inf
        for _ in range(3):
            t0 = time.process_time()
            res[method] = _time_scale(p, tk, None, 100.0, "auto", method)
            best = min(best, time.process_time() - t0)
        cpu[method] = best
    new, old = res["rays"], res["bisection"]
    assert new.status == old.status == "scaled" and new.check.certified and new.below_certified is False
    rel = abs(new.alpha / old.alpha - 1.0)
    ratio = cpu["bisection"] / cpu["rays"]
    print(
        f"\n[bench_time_scale] {task} on {design} at 100 Hz: rays {cpu['rays'] * 1e3:.1f} ms CPU, "
        f"bisection {cpu['bisection'] * 1e3:.1f} ms CPU -> ratio {ratio:.1f}x; alpha {new.alpha:.9g} vs "
        f"{old.alpha:.9g} (rel. diff {rel:.1e})"
    )
    assert rel <= 5e-7 + 1e-9
    if task == "s3q-rectangle":
        assert cpu["rays"] <= TS_TARGET_S, f"time_scale took {cpu['rays']:.3f} s CPU (target {TS_TARGET_S} s)"
        assert ratio >= TS_RATIO, f"speed-up {ratio:.1f}x (target {TS_RATIO}x)"
