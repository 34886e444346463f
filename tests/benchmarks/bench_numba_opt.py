"""Benchmark: numba's LLVM optimisation level, 1 (smqtool's default) against numba's own 3 (issue 12).

Run with

    python -m pytest tests/benchmarks/bench_numba_opt.py -o addopts="" -s

For each level a fresh Python process with an empty ``NUMBA_CACHE_DIR`` and
``NUMBA_OPT`` set measures, on the S3Q prototype and the 20 s S3Q rectangle
under the lab scenario:

- ``cold run``: CPU seconds (user + system, ``getrusage`` of the child) of the README's
  first command, ``smqtool run s3q-prototype s3q-rectangle --scenario s3q-rectangle-lab``,
  on the empty cache (almost all of it compiling), and its wall time;
- ``rigid``: the real-time factor of the compiled 20 s run, best of 3 (wall);
- ``dual``: microseconds per call of the dual allocator on 2000 near-hover wrenches (CPU);
- the final state of the 20 s run, to check both levels give the same numbers.

The two processes run one after the other, so the ratios come from one run of
this file. Asserted: level 1 compiles in less CPU time than level 3, its kernels
run at least 0.8 times as fast (a shared machine's noise), and the results agree
to 1e-12.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import textwrap
import time

CHILD = textwrap.dedent(
    """
    import dataclasses, json, time
    import numpy as np
    from smqtool.allocation import make_allocator
    from smqtool.io import load_design
    from smqtool.simulation import simulate
    from smqtool.simulation.scenario.reader import load_scenario
    from smqtool.trajectory.tasks.task import load_task

    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    sc = load_scenario("s3q-rectangle-lab")
    simulate(p, task, dataclasses.replace(sc, duration=0.5))  # cache load
    sc20 = dataclasses.replace(sc, duration=20.0)
    best, res = float("inf"), None
    for _ in range(3):
        w0 = time.perf_counter()
        res = simulate(p, task, sc20)
        best = min(best, time.perf_counter() - w0)
    alloc = make_allocator(p, "dual")
    W = p.G() + np.random.default_rng(0).normal(size=(2000, 6)) * 0.5
    alloc.solve(W[0])
    c0 = time.process_time()
    for w in W:
        alloc.solve(w)
    dual_us = (time.process_time() - c0) / len(W) * 1e6
    final = np.concatenate([res.series.x[-1], res.series.ypr[-1], res.series.U_cmd[-1]]).tolist()
    print(json.dumps({"rtf": 20.0 / best, "dual_us": dual_us, "final": final}))
    """
)


RUN = ["run", "s3q-prototype", "s3q-rectangle", "--scenario", "s3q-rectangle-lab"]


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _measure(level: str) -> dict:
    with tempfile.TemporaryDirectory(prefix=f"numba-opt{level}-") as tmp:
        env = dict(os.environ, NUMBA_OPT=level, NUMBA_CACHE_DIR=tmp, MPLBACKEND="Agg", SMQTOOL_COMPILE_NOTICE="0")
        c0, w0 = _children_cpu(), time.perf_counter()
        subprocess.run([sys.executable, "-m", "smqtool", *RUN], cwd=tmp, env=env, capture_output=True, check=True)
        cold_cpu, cold_wall = _children_cpu() - c0, time.perf_counter() - w0
        out = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True)
    return {"cold_cpu": cold_cpu, "cold_wall": cold_wall, **json.loads(out.stdout.strip().splitlines()[-1])}


def test_opt_level_1_compiles_faster_and_runs_as_fast():
    m = {level: _measure(level) for level in ("3", "1")}
    print("\nnumba LLVM level   cold run [CPU s / wall s]   rigid 20 s RTF   dual [us/call, CPU]")
    for level, r in m.items():
        print(f"  NUMBA_OPT={level}       {r['cold_cpu']:7.2f} / {r['cold_wall']:6.2f}          "
              f"{r['rtf']:7.1f}x         {r['dual_us']:6.1f}")  # fmt: skip
    lo, hi = m["1"], m["3"]
    print(
        f"  ratio 1/3: cold CPU {lo['cold_cpu'] / hi['cold_cpu']:.2f}, RTF {lo['rtf'] / hi['rtf']:.2f}, "
        f"dual time {lo['dual_us'] / hi['dual_us']:.2f}"
    )
    assert lo["cold_cpu"] < hi["cold_cpu"]
    assert lo["rtf"] >= 0.8 * hi["rtf"]
    assert lo["dual_us"] <= 1.25 * hi["dual_us"]
    assert max(abs(a - b) for a, b in zip(lo["final"], hi["final"], strict=True)) <= 1e-12
