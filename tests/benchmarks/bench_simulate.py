"""Benchmark: closed-loop simulation speed (issues 5, 11, 12). Run with

    python -m pytest tests/benchmarks/bench_simulate.py -o addopts="" -s

The 20 s S3Q rectangle under the lab scenario (noise, delay, gusts, mismatch;
1 kHz sim, 500 Hz control and allocation), ``s3q-prototype s3q-rectangle
--scenario s3q-rectangle-lab``, with the readable Python loop
(``engine="python"``, the baseline) and the compiled loop (the default) in the
same run, for the ``rigid`` and ``quadrotors`` plants. Reported: real-time
factors from wall time (best of 3) and CPU seconds (``time.process_time``),
and the ratio. Targets (issue 12): >= 150x real time for ``rigid``, >= 40x for
``quadrotors``; asserted at a third of that so that a loaded (shared) machine
passes, while the printed figures are the measured ones.
"""

from __future__ import annotations

import dataclasses
import time

from smqtool.io import load_design
from smqtool.simulation import simulate
from smqtool.simulation.scenario.reader import load_scenario
from smqtool.trajectory.tasks.task import load_task

DURATION = 20.0
TARGET = {"rigid": 150.0, "quadrotors": 40.0}


def _best(p, task, sc, plant, engine, repeats):
    """(best wall [s], CPU [s] of that run, result) over ``repeats`` runs."""
    best = (float("inf"), 0.0, None)
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        r = simulate(p, task, sc, plant=plant, engine=engine)
        w, c = time.perf_counter() - w0, time.process_time() - c0
        if w < best[0]:
            best = (w, c, r)
    return best


def test_compiled_loop_real_time_factors():
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    sc = dataclasses.replace(load_scenario("s3q-rectangle-lab"), duration=DURATION)
    simulate(p, task, dataclasses.replace(sc, duration=0.5))  # JIT warm-up / cache load
    lines, ok = [], True
    for plant in ("rigid", "quadrotors"):
        simulate(p, task, dataclasses.replace(sc, duration=0.5), plant=plant)
        py_w, py_c, a = _best(p, task, sc, plant, "python", 1)
        nb_w, nb_c, b = _best(p, task, sc, plant, "compiled", 3)
        assert a.metrics.completed and b.metrics.completed
        rtf, rtf_cpu = DURATION / nb_w, DURATION / nb_c
        lines.append(
            f"  {plant:10s} python:   {py_w:6.3f} s wall ({DURATION / py_w:6.1f}x), "
            f"{py_c:6.3f} s CPU ({DURATION / py_c:6.1f}x)"
            f"\n  {'':10s} compiled: {nb_w:6.3f} s wall ({rtf:6.1f}x), {nb_c:6.3f} s CPU ({rtf_cpu:6.1f}x)"
            f"\n  {'':10s} ratio python / compiled: {py_w / nb_w:5.1f}x wall, {py_c / nb_c:5.1f}x CPU"
            f"  (target {TARGET[plant]:g}x real time)"
        )
        ok = ok and rtf >= TARGET[plant] / 3.0
    print(f"\n{DURATION:g} s S3Q rectangle, s3q-rectangle-lab, 1 kHz sim / 500 Hz control:\n" + "\n".join(lines))
    assert ok
