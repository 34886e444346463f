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
from smqtool.robust.uncertainty_file import load_uncertainty, parse_uncertainty
from smqtool.trajectory.certify import certify
from smqtool.trajectory.tasks.task import load_task
from smqtool.wrenchset.assessment import assess_design

BOX64 = {"name": "box64", "disturbance": {"force_N": [1, 1, 0.5], "torque_Nm": [0.1, 0.1, 0.1]}}


def _cpu(fn):
    c0 = time.process_time()
    out = fn()
    return time.process_time() - c0, out


def test_robust_figures_against_nominal():
    field = load_uncertainty("field-conditions")
    box = parse_uncertainty(BOX64, "box64")
    names = [n for n in bundled_designs() if load_design(n).platform.actuation.rank == 6]
    for n in names:  # compile outside the timing
        assess_design(load_design(n))
    print(f"\n{'design':15s} {'nominal s':>10s} {'box64 s':>9s} {'ratio':>6s} {'field s':>9s} {'ratio':>7s}")
    for n in names:
        p = load_design(n).platform
        tn, _ = _cpu(lambda p=p: assess_design(p))
        tb, _ = _cpu(lambda p=p: robust_capability(p, box))
        tf, _ = _cpu(lambda p=p: robust_capability(p, field))
        print(f"{n:15s} {tn:10.3f} {tb:9.3f} {tb / tn:6.1f} {tf:9.3f} {tf / tn:7.1f}")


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
