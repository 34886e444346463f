"""Capability figures of one candidate: fast path vs the cvxpy reference (issue 13).

Run: ``pytest tests/benchmarks/bench_capability.py -o addopts="" -s``. For every
bundled design and a few seeded random ones, measured in the same run:

- ``fast``: :func:`smqtool.wrenchset.assessment.assess_design` with ``hover="fast"``
  (every check-design figure: actuation, hover allocation, payload, lateral and
  horizontal forces, torques, hover-margin bracket), no cvxpy call;
- ``cvxpy``: :func:`smqtool.wrenchset.reference.cvxpy_rays.reference_capability` (the same capability
  path with the cvxpy SOCP ray shooter) plus the cvxpy SOCP hover allocation: the old check-design path.

Reported: median wall time per candidate, CPU time (``time.process_time``) per
candidate, and the ratio cvxpy / fast. The issue 13 target is a median <= 20 ms.
"""

from __future__ import annotations

import statistics
import time

from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.io import bundled_designs, load_design
from smqtool.wrenchset.assessment import assess_design
from smqtool.wrenchset.reference.cvxpy_rays import reference_capability as capability
from tests.wrenchset.test_rays import _random_platform

REPEAT = 7


def _time(fn, repeat):
    wall, cpu = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def test_capability_speed():
    cases = [(n, load_design(n).platform) for n in bundled_designs()]
    cases += [(f"random-{s}", _random_platform(s)) for s in (1, 2)]
    for _, p in cases:  # compile / load the numba kernels outside the timing
        assess_design(p, hover="fast")
    print(f"\n{'design':15s} {'fast ms':>8s} {'fast cpu':>9s} {'cvxpy ms':>9s} {'cvxpy cpu':>10s} {'ratio':>7s}")
    fast_all, fast_cpu = [], []
    for name, p in cases:
        fw, fc = _time(lambda p=p: assess_design(p, hover="fast"), REPEAT)
        cw, cc = _time(lambda p=p: (SocpAllocator(p).solve(p.G()), capability(p)), 1)
        fast_all.append(fw)
        fast_cpu.append(fc)
        print(f"{name:15s} {1e3 * fw:8.1f} {1e3 * fc:9.1f} {1e3 * cw:9.0f} {1e3 * cc:10.0f} {cw / fw:7.0f}")
    print(f"median fast wall time per candidate: {1e3 * statistics.median(fast_all):.1f} ms")
    print(f"median fast CPU time per candidate: {1e3 * statistics.median(fast_cpu):.1f} ms")
