"""Soak test of the compiled allocators on hostile input (issue 14): 10^6 wrenches per bundled design and solver.

Run: ``pytest tests/benchmarks/bench_allocation_soak.py -o addopts="" -s`` (``SMQ_SOAK_M`` sets the
number of wrenches per design and solver, default 1,000,000). Wrench kinds
(``tests/allocation/hostile.py``): near hover, boxes up to the total thrust, log-uniform magnitudes
1e-12..1e12, exact extremes +-1e308, denormals 5e-324, zeros, and boundary points of the
closed-form support function scaled 1 -+ 1e-9. Every row goes through ``allocate_batch`` and is
checked independently from Lambda (non-finite numbers, (10) against EQ_TOL max(1, |U|), cones and
bounds against CONE_TOL, documented filling of empty rows). Reported per design / solver: those
counts, undecided rows (allowed, by kind), throughput (CPU time, ``time.process_time``) and, as the
ratio baseline measured in the same run, the near-hover throughput of the same solver.
Asserts 0 bad rows.
"""

from __future__ import annotations

import os
import time

import numpy as np

from smqtool.allocation import allocate_batch
from smqtool.allocation.closed_form import closed_form_eligible
from smqtool.io import bundled_designs, load_design
from tests.allocation.hostile import KINDS, bad_rows, check_batch, hostile_wrenches


def _solvers(p):
    out = ["dual"] + (["barrier"] if p.actuation.rank == 6 else [])
    return out + (["closed-form"] if closed_form_eligible(p) is None else [])


def test_soak():
    m = int(os.environ.get("SMQ_SOAK_M", "1000000"))
    print(f"\nload average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; {m} wrenches per design and solver")
    rows = []
    for name in bundled_designs():
        p = load_design(name).platform
        W, kinds = hostile_wrenches(p, np.random.default_rng(2026), m)
        for solver in _solvers(p):
            allocate_batch(p, W[:10], solver=solver)  # compile / load the numba cache outside the timing
            base = p.G() + np.random.default_rng(1).normal(size=(m, 6)) * np.r_[1.5, 1.5, 1.5, 0.2, 0.2, 0.2]
            t0 = time.process_time()
            allocate_batch(p, base, solver=solver)
            t_base = time.process_time() - t0
            t0 = time.process_time()
            b = allocate_batch(p, W, solver=solver)
            t = time.process_time() - t0
            c = check_batch(p, W, b)
            und = {KINDS[k]: int(np.sum(b.undecided & (kinds == k))) for k in range(len(KINDS))}
            rows.append((name, solver, c, und, m / t, m / t_base, int(b.feasible.sum())))
            print(f"  {name} {solver}: {c}, {t:.1f} s CPU", flush=True)
    print(
        f"{'design':14s} {'solver':12s} {'non-finite':>10s} {'eq>tol':>6s} {'cone>tol':>8s} {'bound>tol':>9s} "
        f"{'filling':>7s} {'undecided':>9s} {'feasible':>8s} {'w/s (CPU)':>10s} {'x near-hover':>12s} undecided by kind"
    )
    for name, solver, c, und, tp, tpb, nf in rows:
        kinds_s = ", ".join(f"{k} {v}" for k, v in und.items() if v)
        print(
            f"{name:14s} {solver:12s} {c['nonfinite']:10d} {c['equation']:6d} {c['cone']:8d} {c['bound']:9d} "
            f"{c['filling']:7d} {c['undecided']:9d} {nf:8d} {tp:10.3g} {tp / tpb:12.2f}  {kinds_s}"
        )
    assert all(bad_rows(c) == 0 for _, _, c, *_ in rows)
