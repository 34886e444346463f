"""Benchmarks of the feasible-set code (not in the default run).

Run: ``pytest tests/benchmarks/bench_feasible_set.py -o addopts="" -s``

* closed-form support function vs SOCP support function, per direction, as a
  ratio measured in the same run;
* time to build the default polytopes (force + moment set) per design;
* Hausdorff bound against resolution, with and without sandwich refinement.
"""

import time

import numpy as np

from smqtool.io import load_design
from smqtool.io.loader import bundled_designs
from smqtool.wrenchset.polytopes.force_moment_sets import DEFAULT_DIRECTIONS, DEFAULT_REFINE, feasible_sets, set_oracle
from smqtool.wrenchset.polytopes.polytope import approximate_set
from smqtool.wrenchset.reference.cvxpy_support import SocpSupport
from smqtool.wrenchset.support import support, support_point


def _best(f, repeat=5):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def test_closed_form_vs_socp_support_per_direction():
    print("\nsupport function per direction (6-D wrench directions)")
    print(f"{'design':14s} {'closed form':>12s} {'+ point':>10s} {'SOCP':>10s} {'ratio':>8s}")
    rng = np.random.default_rng(0)
    for name in ("s2q-prototype", "s3q-prototype", "s6q-hexagon"):
        P = load_design(name).platform
        W = rng.standard_normal((20000, 6))
        t_cf = _best(lambda P=P, W=W: support(P, W)) / len(W)
        t_pt = _best(lambda P=P, W=W: support_point(P, W)) / len(W)
        sol = SocpSupport(P)
        Ws = W[:300]
        sol.many(Ws[:10])  # warm-up (canonicalisation)
        t0 = time.perf_counter()
        res = sol.many(Ws)
        t_socp = (time.perf_counter() - t0) / len(Ws)
        assert np.allclose(res.values, support(P, Ws), rtol=1e-6, atol=1e-6)
        print(f"{name:14s} {t_cf * 1e6:9.3f} us {t_pt * 1e6:7.3f} us {t_socp * 1e3:7.3f} ms {t_socp / t_cf:8.0f}x")


def test_time_to_build_default_polytopes():
    print(f"\ndefault polytopes ({DEFAULT_DIRECTIONS} directions, {DEFAULT_REFINE} refinement rounds), force + moment")
    print(f"{'design':14s} {'closed form':>12s} {'eps_f':>8s} {'eps_tau':>8s}")
    for name in bundled_designs():
        P = load_design(name).platform
        feasible_sets(P)  # warm-up
        t = _best(lambda P=P: feasible_sets(P), repeat=3)
        s = feasible_sets(P)
        print(f"{name:14s} {t:10.3f} s {100 * s.force.relative_bound:7.3f}% {100 * s.moment.relative_bound:7.3f}%")
    P = load_design("s3q-prototype").platform
    t = time.perf_counter()
    feasible_sets(P, slice="hover")
    t_slice = time.perf_counter() - t
    t = time.perf_counter()
    feasible_sets(P, method="socp")
    t_socp = time.perf_counter() - t
    t_cf = _best(lambda: feasible_sets(P), repeat=3)
    print(
        f"s3q-prototype: closed form {t_cf:.3f} s, SOCP projections {t_socp:.2f} s "
        f"({t_socp / t_cf:.1f}x), SOCP hover slices {t_slice:.2f} s"
    )


def test_hausdorff_bound_against_resolution():
    print("\nHausdorff bound / diameter against the number of support directions")
    Ns = (125, 250, 500, 1000, 2000, 4000)
    print(f"{'set':28s} {'refine':>6s} " + " ".join(f"{n:>8d}" for n in Ns))
    for name in ("s3q-prototype", "s2q-prototype"):
        P = load_design(name).platform
        for block in ("force", "moment"):
            for refine in (0, DEFAULT_REFINE):
                row = []
                for n in Ns:
                    s = approximate_set(set_oracle(P, block), n, block, "", "closed-form", refine=refine)
                    row.append(100 * s.relative_bound)
                label = f"{name} {block} (dim {s.dimension})"
                print(f"{label:28s} {refine:6d} " + " ".join(f"{r:7.3f}%" for r in row))
