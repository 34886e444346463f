"""The first, compiling run: its real-time factor leaves the compile time out and states it apart (issue 22).

Before, the first ``simulate`` after an install printed "real-time factor 3.7": the kernels'
compilation (seconds) was inside the timed loop. A cold run is forced here by compiling a
fresh numba function inside the loop (a new function always compiles: nothing is cached).
"""

from __future__ import annotations

import time

import numba
import pytest
from typer.testing import CliRunner

import smqtool.simulation.loop.runner as runner_mod
from smqtool.cli import app
from smqtool.simulation.loop.compile_clock import compile_clock

PAUSE = 0.3  # [s] of plain Python work inside the loop, besides the compilation


def _compile_fresh() -> float:
    """Compile (and call) a new numba function; its wall time [s]."""
    t0 = time.perf_counter()

    @numba.njit(cache=False)
    def f(x: float) -> float:
        s = 0.0
        for k in range(10):
            s += x * k
        return s

    f(1.0)
    return time.perf_counter() - t0


def test_compile_clock_sees_a_compilation_and_not_the_rest():
    with compile_clock() as c:
        took = _compile_fresh()
        time.sleep(PAUSE)
    assert 0 < c.seconds <= took
    with compile_clock() as idle:
        time.sleep(0.05)
    assert idle.seconds == 0.0


@pytest.fixture
def cold_loop(monkeypatch):
    """The compiled loop, preceded by a real compilation (as in a first run after an install)."""
    loop = runner_mod.control_loop_compiled

    def cold(*args, **kwargs):
        _compile_fresh()
        return loop(*args, **kwargs)

    monkeypatch.setattr(runner_mod, "control_loop_compiled", cold)


def test_simulate_states_the_compile_time_apart(cold_loop):
    from smqtool.io import load_design
    from smqtool.simulation.scenario.reader import load_scenario
    from smqtool.trajectory.tasks.task import load_task

    p = load_design("s3q-prototype").platform
    res = runner_mod.simulate(p, load_task("s3q-hover"), load_scenario("s3q-hover-lab"), plant="rigid")
    m = res.metrics
    assert res.compile_time_s > 0
    assert m.real_time_factor == pytest.approx(m.simulated_s / m.wall_time_s)


def test_cli_human_output_and_metrics_json_say_the_compile_time(cold_loop, tmp_path):
    r = CliRunner().invoke(app, ["simulate", "s3q-prototype", "s3q-hover", "--duration", "2", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "compile time (first run only)" in r.stdout and "wall time, without compiling" in r.stdout
    import json

    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["compile_time_s"] > 0
    assert doc["real_time_factor"] == pytest.approx(doc["simulated_s"] / doc["wall_time_s"])
    assert "compiling kernels (first run only, not counted)" in (tmp_path / "report.html").read_text()


def test_a_cached_run_has_no_compile_row(tmp_path):
    r = CliRunner().invoke(app, ["simulate", "s3q-prototype", "s3q-hover", "--duration", "1", "--out", str(tmp_path)])
    r = CliRunner().invoke(app, ["simulate", "s3q-prototype", "s3q-hover", "--duration", "1", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "compile time" not in r.stdout and "wall time" in r.stdout
