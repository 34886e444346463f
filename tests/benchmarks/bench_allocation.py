"""Allocation speed: barrier and closed form vs cvxpy+Clarabel and vs Clarabel's own API (issue 4).

Run: ``pytest tests/benchmarks/bench_allocation.py -o addopts="" -s``. Every
ratio is against a baseline measured in the same run on the same wrenches:

- ``cvxpy``: :class:`SocpAllocator` (cvxpy + Clarabel, DPP problem built once), per call;
- ``clarabel``: Clarabel's own Python API, matrices built once, only ``b`` updated,
  default Clarabel tolerances (1e-8), raw solve without building a result object;
- ``barrier`` / ``dual`` / ``closed-form``: a full ``solve`` returning an AllocationResult
  (one allocator in a loop; the barrier warm-starts), and ``allocate_batch`` for the batch figures;
  ``paper barrier``: ``BarrierAllocator(exact=False)`` (no active-set step, no
  KKT polish), single calls, for comparison.

Two wrench sets per design: ``near-hover`` (G plus small perturbations, the
typical certification load, mostly strictly inside the set) and ``random``
(-B Lambda with random Lambda inside the cones, where about half of the
optimal allocations press on a limit).
"""

from __future__ import annotations

import time

import numpy as np

from smqtool.allocation import allocate_batch, make_allocator
from smqtool.allocation.barrier import BarrierAllocator
from smqtool.allocation.socp_clarabel import ClarabelAllocator
from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.io import load_design
from smqtool.model.actuation import analyse_actuation
from tests.allocation.conftest import feasible_wrenches

DESIGNS = ("s3q-prototype", "s6q-hexagon", "s2q-prototype", "collinear-3q")


def _sets(p, rng, m):
    near = p.G() + rng.normal(size=(m, 6)) * np.r_[1.5, 1.5, 1.5, 0.2, 0.2, 0.2]
    N = analyse_actuation(p).unactuated
    near -= (near @ N) @ N.T  # stay in range(B) for rank-5 designs
    return {"near-hover": near, "random": feasible_wrenches(p, rng, m)}


def _per_call(fn, W, repeat=3, chunk=100):
    """Mean time per call [s]: each chunk of wrenches is timed ``repeat`` times and its best
    time kept (the 2 cores are shared with other work; the minimum filters interruptions)."""
    total = 0.0
    for k in range(0, len(W), chunk):
        part = W[k : k + chunk]
        best = np.inf
        for _ in range(repeat):
            t0 = time.perf_counter()
            for U in part:
                fn(U)
            best = min(best, time.perf_counter() - t0)
        total += best
    return total / len(W)


def test_single_call_and_batch_speed():
    import os

    print(f"\nload average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    rng = np.random.default_rng(1)
    rows = []
    for name in DESIGNS:
        p = load_design(name).platform
        auto = make_allocator(p, "auto").name
        rank6 = analyse_actuation(p).rank == 6
        solvers = (["barrier"] if rank6 else []) + ([auto, "dual"] if auto != "dual" else ["dual"])
        clar = ClarabelAllocator(p, tol=1e-8)
        cvx = SocpAllocator(p)
        for set_name, W in _sets(p, rng, 10_000).items():
            t_clar = _per_call(clar.solve_raw, W[:1000], repeat=3)
            t_cvx = _per_call(cvx.solve, W[:150], repeat=1, chunk=150)
            for solver in solvers:
                fast = make_allocator(p, solver)
                allocate_batch(p, W[:10], solver=solver)  # compile / load the numba cache outside the timings
                fast.solve(W[0])
                t_fast = _per_call(fast.solve, W[:1000], repeat=5)
                t_paper = np.nan
                if solver == "barrier":
                    paper = BarrierAllocator(p, exact=False)
                    paper.solve(W[0])
                    t_paper = _per_call(paper.solve, W[:1000], repeat=3)
                best = np.inf
                for _ in range(7):  # best of 7: the 2 cores are shared with other work
                    t0 = time.perf_counter()
                    b = allocate_batch(p, W, solver=solver)
                    best = min(best, time.perf_counter() - t0)
                rows.append(
                    (name, set_name, solver, solver == auto, t_fast, t_clar, t_cvx, best, b.feasible.mean(), t_paper)
                )
    print()
    print(
        f"{'design':15s} {'wrenches':11s} {'solver':12s} {'single [us]':>11s} {'Clarabel [us]':>13s} "
        f"{'cvxpy [us]':>10s} {'x Clarabel':>10s} {'x cvxpy':>8s} {'batch 10k [ms]':>14s} "
        f"{'batch [us/w]':>12s} {'batch x Clarabel':>16s} {'batch x cvxpy':>13s} {'feasible':>8s} "
        f"{'paper barrier [us]':>18s}"
    )
    for name, set_name, solver, is_auto, tf, tc, tx, tb, fr, tp in rows:
        label = solver + (" (auto)" if is_auto else "")
        print(
            f"{name:15s} {set_name:11s} {label:12s} {tf * 1e6:11.2f} {tc * 1e6:13.1f} {tx * 1e6:10.0f} "
            f"{tc / tf:10.1f} {tx / tf:8.0f} {tb * 1e3:14.1f} {tb / 1e4 * 1e6:12.3f} {tc / (tb / 1e4):16.0f} "
            f"{tx / (tb / 1e4):13.0f} {fr:8.3f}"
            f" {tp * 1e6:18.1f}"
        )
    # Targets of issue 4 for the solver ``auto`` picks, on both wrench sets:
    # single call >= 5x and batch of 10,000 >= 50x per wrench faster than Clarabel's own API.
    for name, set_name, solver, is_auto, tf, tc, _, tb, _, _ in rows:
        if is_auto:
            assert tc / tf >= 5, (name, set_name, solver, tc / tf)
            assert tc / (tb / 1e4) >= 50, (name, set_name, solver, tc / (tb / 1e4))
