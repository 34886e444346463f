"""Report writing speed: ``simulation_files`` of the S3Q rectangle run (issue 12: warm ``smqtool run`` <= 5 s).

Run: ``pytest tests/benchmarks/bench_report.py -o addopts="" -s``. CPU time
(``time.process_time``), best of 3, of each figure built and encoded as the report
embeds it, and of the whole ``simulation_files`` (figures, CSV, JSON, HTML). The
baseline, measured in the same run on the same result, is the same figures with a
``tight_layout`` pass before encoding (what every figure of the report did before
the fixed layouts). The closing note of issue 12 gives the figures measured against
the previous code itself (1.72-1.87 s before, 0.94-0.96 s after, in a warm ``run``).
"""

from __future__ import annotations

import time

from smqtool.io.loader import load_design
from smqtool.report.figure_io import figure_png
from smqtool.report.simulation.outputs import (
    actuator_figure,
    lyapunov_figure,
    simulation_files,
    tracking_figure,
    wrench_orbit_figure,
)
from smqtool.simulation.loop.runner import simulate
from smqtool.simulation.scenario.spec import ScenarioSpec
from smqtool.trajectory.tasks.task import load_task
from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets


def _best(f, n: int = 3) -> float:
    out = []
    for _ in range(n):
        t0 = time.process_time()
        f()
        out.append(time.process_time() - t0)
    return min(out)


def test_report_writing_speed():
    p = load_design("s3q-prototype").platform
    res = simulate(p, load_task("s3q-rectangle"), ScenarioSpec())
    sets = feasible_sets(p)
    s, names = res.series, res.quadrotor_names
    builders = {
        "tracking": lambda: tracking_figure(s),
        "actuators": lambda: actuator_figure(s, p, names),
        "lyapunov": lambda: lyapunov_figure(s),
        "wrench orbit": lambda: wrench_orbit_figure(res, sets),
    }
    figure_png(tracking_figure(s))  # fonts loaded once, outside the timings
    total_new = total_old = 0.0
    print(f"\n{s.t.size} control steps; CPU s, best of 3")
    for name, build in builders.items():
        new = _best(lambda b=build: figure_png(b(), dpi=90))

        def legacy(b=build):
            fig = b()
            fig.tight_layout()
            figure_png(fig, dpi=90)

        old = _best(legacy)
        total_new += new
        total_old += old
        print(f"  {name:13s} fixed layout {new:.3f}   with tight_layout {old:.3f}   ratio {old / new:.2f}")
    whole = _best(lambda: simulation_files(res, p, sets))
    print(f"  figures {total_new:.3f} (tight_layout: {total_old:.3f}); whole simulation_files {whole:.3f}")
    assert total_new < total_old
    assert whole < 2.5  # the report's share of the 5 s warm-run target, with margin for a loaded machine
