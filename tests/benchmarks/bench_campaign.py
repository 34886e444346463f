"""Campaign speed (issue 20): 1,000 runs of s3q-rectangle-lab on the rigid plant, 1 and 2 workers, in one run.

Run: ``pytest tests/benchmarks/bench_campaign.py -o addopts="" -s`` (or ``python -m tests.benchmarks.bench_campaign``).
``SMQTOOL_BENCH_RUNS`` (default 1000), ``SMQTOOL_BENCH_QUAD_RUNS`` (200) and ``SMQTOOL_BENCH_MUJOCO_RUNS``
(40; 0 skips) set the sizes.

Figures, all measured here:

- wall time of each campaign, with its Dask LocalCluster's start and close;
- CPU time: this process (``time.process_time``) plus the worker processes (``getrusage(RUSAGE_CHILDREN)``
  after the cluster has closed, so every worker and nanny process was reaped);
- the runs' own CPU time: the sum, over runs, of ``thread_time`` around ``simulate`` inside the worker (the
  worker's other threads, heartbeats and the like, count as overhead);
- the cores the campaign got: its CPU time over its wall time (the machine is shared: fewer than the
  workers when other processes run);
- the per-run overhead: (campaign CPU - start/close CPU of an idle cluster of the same size - runs' CPU)
  / runs, as a fraction of the mean run CPU; the idle cluster is measured in this run too;
- the serial overhead (no Dask): this process's CPU time of ``run_campaign`` minus the runs' CPU;
- the 1-minute load average before each campaign (the machine is shared).

The targets: 1,000 rigid runs <= 60 s wall with 2 workers; 2 workers >= 1.7x one worker; per-run
overhead < 20 % of a run's CPU; >= 200 quadrotors runs <= 120 s wall with 2 workers.
"""

from __future__ import annotations

import os
import resource
import tempfile
import time
from pathlib import Path
from typing import Any

from smqtool.campaign import run_campaign
from smqtool.campaign.setup import build_campaign
from smqtool.parallel import open_backend

DESIGN, TASK, SCENARIO = "s3q-prototype", "s3q-rectangle", "s3q-rectangle-lab"


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _idle_cluster(workers: int) -> dict[str, float]:
    """Wall and CPU time of starting and closing an idle LocalCluster (no work)."""
    w0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
    with open_backend(workers) as b:
        b.client.run(lambda: None)  # every worker is up
    return {"wall": time.perf_counter() - w0, "cpu": time.process_time() - c0 + _children_cpu() - k0}


def _campaign(plant: str, runs: int, workers: int, uncertainty: str | None = None) -> dict[str, Any]:
    spec = build_campaign(DESIGN, TASK, SCENARIO, runs=runs, plant=plant, uncertainty=uncertainty)
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        w0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
        with open_backend(workers) as b:
            res = run_campaign(spec, Path(tmp), b)
        wall = time.perf_counter() - w0
        cpu = time.process_time() - c0 + _children_cpu() - k0
    return {"plant": plant, "runs": runs, "workers": workers, "wall": wall, "cpu": cpu, "run_cpu": res.run_cpu_s,
            "load": load, "success": res.summary.success_rate}  # fmt: skip


def _line(r: dict[str, Any], idle: dict[str, float] | None) -> str:
    per_run = r["run_cpu"] / r["runs"]
    fixed = idle["cpu"] if idle else 0.0
    over = (r["cpu"] - fixed - r["run_cpu"]) / r["runs"]
    return (
        f"{r['plant']:>10} {r['runs']:>5} runs, {r['workers']} worker(s): "
        f"wall {r['wall']:6.1f} s, CPU {r['cpu']:6.1f} s"
        f" (runs {r['run_cpu']:6.1f} s, {1e3 * per_run:.1f} ms each); overhead {1e3 * over:+.2f} ms/run = "
        f"{100 * over / per_run:+.1f} % of a run's CPU; cores used (CPU / wall) {r['cpu'] / r['wall']:.2f}; "
        f"load {r['load']:.2f}; success {r['success']:.3f}"
    )


def _serial_overhead(runs: int) -> str:
    spec = build_campaign(DESIGN, TASK, SCENARIO, runs=runs)
    with tempfile.TemporaryDirectory() as tmp, tempfile.TemporaryDirectory() as warm, open_backend(0) as b:
        run_campaign(build_campaign(DESIGN, TASK, SCENARIO, runs=2), Path(warm), b)  # kernels loaded, caches warm
        c0 = time.process_time()
        res = run_campaign(spec, Path(tmp), b)
        cpu = time.process_time() - c0
    over = (cpu - res.run_cpu_s) / runs
    return (
        f"serial, {runs} runs: CPU {cpu:.2f} s, runs {res.run_cpu_s:.2f} s; overhead {1e3 * over:.2f} ms/run = "
        f"{100 * over / (res.run_cpu_s / runs):.1f} % of a run's CPU"
    )


def main() -> list[str]:
    """Run every figure; returns the report lines (also printed)."""
    n = int(os.environ.get("SMQTOOL_BENCH_RUNS", "1000"))
    nq = int(os.environ.get("SMQTOOL_BENCH_QUAD_RUNS", "200"))
    nm = int(os.environ.get("SMQTOOL_BENCH_MUJOCO_RUNS", "40"))
    lines = [_serial_overhead(100)]
    print(lines[-1], flush=True)
    idle = {w: _idle_cluster(w) for w in (1, 2)}
    for w, f in idle.items():
        lines.append(f"idle LocalCluster of {w}: start + close wall {f['wall']:.1f} s, CPU {f['cpu']:.1f} s")
        print(lines[-1], flush=True)
    two = _campaign("rigid", n, 2)
    lines.append(_line(two, idle[2]))
    print(lines[-1], flush=True)
    one = _campaign("rigid", n, 1)
    lines.append(_line(one, idle[1]))
    print(lines[-1], flush=True)
    lines.append(f"rigid speed-up, 2 workers over 1 (wall, same run): {one['wall'] / two['wall']:.2f}x")
    print(lines[-1], flush=True)
    q = _campaign("quadrotors", nq, 2)
    lines.append(_line(q, idle[2]))
    print(lines[-1], flush=True)
    if nm:
        m = _campaign("mujoco", nm, 2)
        lines.append(_line(m, idle[2]))
        print(lines[-1], flush=True)
    return lines


def test_campaign_speed() -> None:
    main()


if __name__ == "__main__":
    main()
