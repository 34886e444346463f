"""Robust design (issue 19): worst-case figures and robust certificates against the nominal ones.

Run: ``pytest tests/benchmarks/bench_robust.py -o addopts="" -s``. Measured in the same run, CPU
time (``time.process_time``), on every bundled design of rank 6:

- robust check-design figures (:func:`smqtool.robust.figures.robust_capability`) with a payload box,
  thrust and joint-range degradation and a disturbance box (``field-conditions``: 1,152 vertices; and
  a 2^6-vertex disturbance-only set), against the nominal figures
  (:func:`smqtool.wrenchset.assessment.assess_design`): the ratio; the issue's target is <= 10x;
- a robust certificate of the 2,400-sample S3Q rectangle (rate 100 Hz, 24 s) against the 2^6
  disturbance vertices, against the nominal certificate; the issue's target is <= 2 s.
"""

from __future__ import annotations

import time

from smqtool.io import bundled_designs, load_design
from smqtool.robust.certify import robust_certify
from smqtool.robust.figures import robust_capability
from smqtool.robust.time_optimal import robust_time_optimal
from smqtool.robust.uncertainty_file import load_uncertainty, parse_uncertainty
from smqtool.robust.vertices import vertices
from smqtool.trajectory.certify import certify
from smqtool.trajectory.tasks.task import load_task
from smqtool.trajectory.topp.path_dynamics import geometric_path
from smqtool.trajectory.topp.reachability import ToppLimits, time_optimal
from smqtool.wrenchset.assessment import assess_design

BOX64 = {"name": "box64", "disturbance": {"force_N": [1, 1, 0.5], "torque_Nm": [0.1, 0.1, 0.1]}}
#: The issue's example set: a payload box, thrust and joint-range degradation and a disturbance box (field-conditions
#: without its mass and inertia scales): 9 x 64 = 576 vertices.
EXAMPLE = {
    "name": "example",
    "payload": {"mass_kg": [0, 0.5], "com_m": {"min": [-0.02, -0.02, 0.0], "max": [0.02, 0.02, 0.04]}},
    "thrust_scale": [0.85, 1.0],
    "joint_range_deg_delta": [-2, 0],
    "disturbance": {"force_N": [1, 1, 0.5], "torque_Nm": [0.1, 0.1, 0.1], "frame": "world"},
}


def _cpu(fn):
    c0 = time.process_time()
    out = fn()
    return time.process_time() - c0, out


def test_robust_figures_against_nominal():
    sets = [("box64", parse_uncertainty(BOX64, "box64")), ("example", parse_uncertainty(EXAMPLE, "example")),
            ("field", load_uncertainty("field-conditions"))]  # fmt: skip
    names = [n for n in bundled_designs() if load_design(n).platform.actuation.rank == 6]
    for n in names:  # compile outside the timing
        assess_design(load_design(n))
        robust_capability(load_design(n).platform, sets[0][1])
    head = "".join(f" {k + ' s':>10s} {'ratio':>6s}" for k, _ in sets)
    print(
        f"\n{'design':15s} {'nominal s':>10s}{head}   (vertices: {', '.join(str(len(vertices(u))) for _, u in sets)})"
    )
    for n in names:
        p = load_design(n).platform
        tn = min(_cpu(lambda p=p: assess_design(p))[0] for _ in range(3))
        row = f"{n:15s} {tn:10.3f}"
        for _, u in sets:
            t = min(_cpu(lambda p=p, u=u: robust_capability(p, u))[0] for _ in range(2))
            row += f" {t:10.3f} {t / tn:6.1f}"
        print(row)


def test_robust_time_optimal_against_nominal():
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    lim = ToppLimits(safety=0.1)
    u = parse_uncertainty({"name": "payload", "payload": {"mass_kg": [0, 0.3], "com_m": {"min": [-0.03, -0.03, 0.0],
                           "max": [0.03, 0.03, 0.05]}}, "mass_scale": [0.95, 1.05], "thrust_scale": [0.9, 1.0],
                           "joint_range_deg_delta": [-2, 0]}, "payload")  # fmt: skip
    box = parse_uncertainty(BOX64, "box64")
    tn, nom = _cpu(lambda: time_optimal(p, geometric_path(task), 200, lim, mvc=False))
    print(f"\nnominal time-optimal (grid 200): {nom.duration:.4f} s, {tn:.2f} s CPU")
    for uu in (u, box):
        tr, r = _cpu(lambda uu=uu: robust_time_optimal(p, task, uu, 200, lim))
        print(
            f"robust vs {uu.name} ({r.n_vertices} vertices): {r.result.duration:.4f} s, {tr:.2f} s CPU "
            f"(ratio {tr / tn:.1f}; working set <= {r.max_working_set}, {r.extra_rounds} extra rounds)"
        )


def test_robust_certificate_of_2400_samples_against_64_vertices():
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    box = parse_uncertainty(BOX64, "box64")
    certify(p, task, rate=100.0)  # compile
    tn, c = _cpu(lambda: certify(p, task, rate=100.0))
    tr, r = _cpu(lambda: robust_certify(p, task, box, rate=100.0))
    print(f"\nnominal certificate: {tn:.3f} s CPU ({c.t.size} samples + {c.dense_samples} dense)")
    print(f"robust certificate: {tr:.3f} s CPU ({r.n_vertices} vertices x {r.n_samples} points), ratio {tr / tn:.1f}")
    assert r.certified
