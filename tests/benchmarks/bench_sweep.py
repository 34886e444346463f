"""Benchmark: design sweeps on Dask (targets: 1,000 candidates <= 60 s with 2 workers; 2 workers >= 1.6x 1 worker;
200 candidates x one task with certification and alpha <= 60 s).

Run with ``pytest tests/benchmarks/bench_sweep.py -o addopts="" -s``. Wall time is measured from the moment the
cluster is up (its start-up is printed separately); CPU time is ``time.process_time`` summed over the worker
processes (asked from each worker before and after) plus the driver's own. The 1-worker run is the baseline for
the scaling ratio, measured in the same run on the same candidates.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from smqtool.io.loader import designs_dir
from smqtool.parallel import open_backend
from smqtool.studio.spec import read_spec
from smqtool.studio.sweep import run_sweep

SWEEP = designs_dir() / "sweeps" / "capability-sobol.yaml"
TASK_EXTRA = "metrics:\n  - tasks.s3q-rectangle.alpha\n  - tasks.s3q-rectangle.certified\n"


def _spec(tmp: Path, samples: int, extra: str = ""):
    text = SWEEP.read_text().replace("samples: 1000", f"samples: {samples}") + extra
    p = tmp / f"sweep-{samples}-{len(extra)}.yaml"
    p.write_text(text)
    return read_spec(p)


def _worker_cpu(client) -> float:
    return sum(client.run(time.process_time).values())


def _timed(spec, out: Path, workers: int) -> tuple[float, float, float, int]:
    t0 = time.perf_counter()
    with open_backend(workers) as b:
        startup = time.perf_counter() - t0
        b.client.run(_warm)
        cpu0, own0 = _worker_cpu(b.client), time.process_time()
        t1 = time.perf_counter()
        o = run_sweep(spec, out, b)
        wall = time.perf_counter() - t1
        cpu = _worker_cpu(b.client) - cpu0 + time.process_time() - own0
    return wall, cpu, startup, sum(r.status == "ok" for r in o.rows)


def _warm() -> None:
    """Import the evaluation stack and compile its kernels on a worker (not part of the figure)."""
    from smqtool.io.loader import load_design
    from smqtool.studio.assess import design_figures

    design_figures(load_design("s3q-prototype"))


def test_1000_candidates_with_two_workers(tmp_path):
    spec = _spec(tmp_path, 1000)
    wall, cpu, startup, ok = _timed(spec, tmp_path / "o2", 2)
    print(
        f"\n[bench_sweep] 1000-candidate capability sweep, 2 workers: {wall:.1f} s wall "
        f"({1e3 * wall / 1000:.1f} ms/candidate), {cpu:.1f} s CPU ({1e3 * cpu / 1000:.1f} ms CPU/candidate), "
        f"cluster start-up {startup:.1f} s, {ok} ok; target <= 60 s"
    )
    assert wall <= 60.0


def test_two_workers_vs_one(tmp_path):
    spec = _spec(tmp_path, 200)
    w1, c1, _, _ = _timed(spec, tmp_path / "o1", 1)
    w2, c2, _, _ = _timed(spec, tmp_path / "o2", 2)
    assert (tmp_path / "o1" / "results.csv").read_text() == (tmp_path / "o2" / "results.csv").read_text()
    print(
        f"\n[bench_sweep] 200 candidates: 1 worker {w1:.2f} s wall ({c1:.2f} s CPU), 2 workers {w2:.2f} s wall "
        f"({c2:.2f} s CPU): speed-up {w1 / w2:.2f}x (target >= 1.6x)"
    )
    assert w1 / w2 >= 1.6


def test_200_candidates_with_task_certification_and_alpha(tmp_path):
    spec = _spec(tmp_path, 200, TASK_EXTRA)
    wall, cpu, startup, ok = _timed(spec, tmp_path / "o", 2)
    print(
        f"\n[bench_sweep] 200 candidates x s3q-rectangle (certified + alpha), 2 workers: {wall:.1f} s wall, "
        f"{cpu:.1f} s CPU ({1e3 * cpu / 200:.0f} ms CPU/candidate), {ok} ok; target <= 60 s"
    )
    assert wall <= 60.0


if __name__ == "__main__":
    pytest.main([__file__, "-o", "addopts=", "-s"])
