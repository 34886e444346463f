"""The ``mujoco`` plant's fast loop (``engine="compiled"``) against its readable Python loop (``engine="python"``).

Both drive the same MuJoCo model with the same random stream; the fast loop
computes the frame state, the external wrench, the sensor and the control step
in numba instead of numpy, so the two agree to rounding (measured about 1e-12
relative). Where the nearest-feasible projection (an SOCP solved to about 1e-9)
acts, a rounding-level change of its input moves its answer by up to its
tolerance and the loop carries that on: those runs agree to ``RTOL_PROJECTED``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from smqtool.control.se3 import Gains
from smqtool.io import load_design
from smqtool.simulation import simulate
from smqtool.simulation.scenario.reader import load_scenario
from smqtool.simulation.scenario.spec import EventSpec, ScenarioSpec
from smqtool.trajectory.tasks.task import load_task
from tests.helpers import assert_same_run as _assert_same_run
from tests.helpers import run_both_engines

pytest.importorskip("mujoco")

RTOL = 1e-9
RTOL_PROJECTED = 1e-6

# each bundled scenario with its design and task, long enough to meet its first event
BUNDLED = [
    ("s2q-prototype", "s2q-circle", "s2q-circle-lab", 1.0),
    ("s2q-prototype", "s2q-hover", "s2q-contact", 9.0),
    ("s3q-prototype", "s3q-hover", "s3q-hover-lab", 2.0),
    ("s3q-prototype", "s3q-hover", "s3q-interaction", 4.5),
    ("s3q-prototype", "s3q-rectangle", "s3q-rectangle-lab", 2.0),
]


def _run_both(design, task, scenario, **kw):
    return run_both_engines(design, task, scenario, "mujoco", **kw)


def assert_same_run(a, b, rtol=RTOL):
    _assert_same_run(a, b, rtol)


@pytest.mark.parametrize("design, task, scenario, duration", BUNDLED, ids=[b[2] for b in BUNDLED])
def test_fast_loop_equals_the_python_loop_on_every_bundled_scenario(design, task, scenario, duration):
    sc = dataclasses.replace(load_scenario(scenario), duration=duration)
    a, b = _run_both(design, task, sc)
    assert a.metrics.completed and a.metrics.infeasible_steps == 0
    assert_same_run(a, b)


def test_fast_loop_equals_the_python_loop_on_the_full_rectangle_lab():
    """The issue-11 run: 24 s, noise, 25 ms delay, gusts, mismatch (several blocks of pre-drawn normals)."""
    a, b = _run_both("s3q-prototype", "s3q-rectangle", load_scenario("s3q-rectangle-lab"))
    assert a.series.t.size == 12001 and a.metrics.completed
    assert_same_run(a, b)


@pytest.mark.parametrize("policy", ["nearest", "stop"])
def test_infeasible_commands_and_joint_stops_are_handled_the_same(policy):
    """A 20 N side push on a hovering S3Q: projected commands with the joints on their stops, or a stop."""
    ev = EventSpec(0.3, 0.8, np.array([20.0, 0.0, 0.0]), np.zeros(3), "world", "com")
    sc = ScenarioSpec(duration=1.2, events=(ev,), infeasible_policy=policy)
    a, b = _run_both("s3q-prototype", "s3q-hover", sc)
    if policy == "stop":
        assert a.metrics.status == "stopped" and a.series.t.size < 600
        assert_same_run(a, b)
    else:
        m = a.metrics.to_dict()
        assert a.metrics.completed and a.metrics.infeasible_steps > 10
        assert min(m["joint_stop_steps"]) > 0 and a.series.on_stop.any()
        assert_same_run(a, b, RTOL_PROJECTED)


def test_divergence_is_detected_the_same():
    """Negative damping: the run diverges, at the same step in both loops."""
    sc = ScenarioSpec(duration=20.0, initial_position_error=np.array([0.1, 0.0, 0.0]))
    a, b = _run_both("s3q-prototype", "s3q-hover", sc, gains=Gains(k_x=20.0, k_r=12.0, k_v=-40.0))
    assert a.metrics.status == "diverged" and a.series.t.size < 5000
    assert_same_run(a, b)


def test_no_delay_and_an_allocator_without_a_kernel():
    """No delay (the measurement is the true state now) and ``socp`` (every command through its solve)."""
    sc = dataclasses.replace(load_scenario("s3q-rectangle-lab"), duration=0.3, delay=0.0)
    a, b = _run_both("s3q-prototype", "s3q-rectangle", sc, solver="socp")
    assert a.metrics.completed
    assert_same_run(a, b)


def test_progress_is_reported_to_the_end():
    p = load_design("s3q-prototype").platform
    seen: list[float] = []
    simulate(p, load_task("s3q-hover"), ScenarioSpec(duration=3.0), plant="mujoco", progress=seen.append)
    assert len(seen) >= 2 and seen == sorted(seen) and seen[-1] == 1.0
