"""The compiled closed loop (``engine="compiled"``) against the readable Python loop (``engine="python"``).

Both run the same run (same random stream, same kernels for the integration and
the allocation); the compiled loop re-implements the sensor, the environment and
the control step in numba, so the two agree to rounding. Where the
nearest-feasible projection (an SOCP solved by Clarabel to about 1e-9) acts,
a rounding-level change of its input moves its answer by up to its tolerance,
and the loop carries that on: those runs agree to ``RTOL_PROJECTED``.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from smqtool.allocation.kernels.record import ALLOC_CLOSED_FORM, ALLOC_DUAL, ALLOC_PYTHON
from smqtool.control.se3 import Gains
from smqtool.control.signals import FrameState
from smqtool.errors import ArgumentError
from smqtool.geometry.so3 import exp_so3
from smqtool.io import load_design
from smqtool.simulation import simulate
from smqtool.simulation.kernels.environment import env_wrench, pack_environment
from smqtool.simulation.kernels.loop import loop_for
from smqtool.simulation.kernels.step_variants import LAW_S2Q, LAW_SE3, STEPS, step_index
from smqtool.simulation.loop import python_loop as _loop_python
from smqtool.simulation.loop.run_setup import prepare
from smqtool.simulation.loop.runner import gains_for
from smqtool.simulation.scenario.reader import load_scenario
from smqtool.simulation.scenario.spec import EventSpec, ScenarioSpec
from smqtool.trajectory.tasks.task import load_task
from tests.helpers import assert_same_run as _assert_same_run
from tests.helpers import run_both_engines

#: Agreement without projections: relative, or absolute on quantities near zero.
RTOL = 1e-9
#: Agreement on runs where the nearest-feasible projection acted (module docstring).
RTOL_PROJECTED = 1e-6

# (design, task, scenario, duration [s]): each bundled scenario with its design and task (the file's
# header), long enough to meet its first event
BUNDLED = [
    ("s2q-prototype", "s2q-circle", "s2q-circle-lab", 2.0),
    ("s2q-prototype", "s2q-hover", "s2q-contact", 9.0),
    ("s3q-prototype", "s3q-hover", "s3q-hover-lab", 2.0),
    ("s3q-prototype", "s3q-hover", "s3q-interaction", 4.5),
    ("s3q-prototype", "s3q-rectangle", "s3q-rectangle-lab", 2.0),
]


def _run_both(design, task, scenario, plant="rigid", **kw):
    return run_both_engines(design, task, scenario, plant, **kw)


def assert_same_run(a, b, rtol=RTOL):
    _assert_same_run(a, b, rtol)


@pytest.mark.parametrize("plant", ["rigid", "quadrotors"])
@pytest.mark.parametrize("design, task, scenario, duration", BUNDLED, ids=[b[2] for b in BUNDLED])
def test_compiled_loop_equals_the_python_loop_on_every_bundled_scenario(design, task, scenario, duration, plant):
    sc = dataclasses.replace(load_scenario(scenario), duration=duration)
    a, b = _run_both(design, task, sc, plant)
    assert a.metrics.completed
    projected = a.metrics.infeasible_steps > 0
    assert_same_run(a, b, RTOL_PROJECTED if projected else RTOL)


def test_compiled_loop_equals_the_python_loop_on_the_full_rectangle_lab():
    """The whole 24 s rectangle with noise, delay, gusts and mismatch (several blocks of pre-drawn normals)."""
    a, b = _run_both("s3q-prototype", "s3q-rectangle", load_scenario("s3q-rectangle-lab"))
    assert a.series.t.size == 12001 and a.metrics.infeasible_steps == 0
    assert_same_run(a, b)


@pytest.mark.parametrize("policy", ["nearest", "stop"])
@pytest.mark.parametrize("plant", ["rigid", "quadrotors"])
def test_infeasible_commands_are_handled_the_same(policy, plant):
    """A 20 N side push on a hovering S3Q: infeasible commands, projected (nearest) or ending the run (stop)."""
    ev = EventSpec(0.3, 0.8, np.array([20.0, 0.0, 0.0]), np.zeros(3), "world", "com")
    sc = ScenarioSpec(duration=1.2, events=(ev,), infeasible_policy=policy)
    a, b = _run_both("s3q-prototype", "s3q-hover", sc, plant)
    if policy == "stop":  # the series end before the infeasible step
        assert a.metrics.status == "stopped" and a.metrics.reason.startswith("stopped: infeasible command at t = ")
        assert a.series.t.size < 600
    else:
        assert a.metrics.completed and a.metrics.infeasible_steps > 10
    assert_same_run(a, b, RTOL_PROJECTED)


def test_divergence_is_detected_the_same():
    """Negative damping: the run diverges, at the same step in both loops."""
    sc = ScenarioSpec(duration=20.0, initial_position_error=np.array([0.1, 0.0, 0.0]))
    g = Gains(k_x=20.0, k_r=12.0, k_v=-40.0)
    a, b = _run_both("s3q-prototype", "s3q-hover", sc, gains=g)
    assert a.metrics.status == "diverged" and a.metrics.reason.startswith("diverged at t = ")
    assert a.series.t.size < 5000
    assert_same_run(a, b)


@pytest.mark.parametrize("solver", ["barrier", "socp"])
def test_allocators_without_a_loop_kernel_run_through_their_solve(solver):
    """``barrier`` (warm-started) and ``socp`` have no kernel in the loop: every step calls their solve."""
    sc = dataclasses.replace(load_scenario("s3q-rectangle-lab"), duration=0.3)
    a, b = _run_both("s3q-prototype", "s3q-rectangle", sc, solver=solver)
    assert_same_run(a, b)


def test_progress_is_reported_to_the_end():
    p = load_design("s3q-prototype").platform
    seen: list[float] = []
    simulate(p, load_task("s3q-hover"), ScenarioSpec(duration=10.0), progress=seen.append)
    assert len(seen) >= 2 and seen == sorted(seen) and seen[-1] == 1.0


def test_engine_is_checked():
    p = load_design("s3q-prototype").platform
    with pytest.raises(ArgumentError, match="engine"):
        simulate(p, load_task("s3q-hover"), ScenarioSpec(duration=0.1), engine="fortran")


def test_env_kernel_matches_the_python_environment():
    """Events (world/body frame, CoM / tool tip / a point), the task's wrench, OU gusts and roll damping."""
    p = load_design("s2q-prototype").platform
    task = load_task("s2q-hover")
    evs = (
        EventSpec(0.0, 1.0, np.array([1.0, -2.0, 3.0]), np.array([0.1, 0.2, -0.3]), "world", "tool-tip"),
        EventSpec(0.5, 2.0, np.array([-4.0, 0.5, 1.0]), np.array([0.0, -0.2, 0.4]), "body", np.array([0.1, 0.0, 0.2])),
        EventSpec(1.5, 3.0, np.array([0.0, 2.0, -1.0]), np.zeros(3), "world", "com"),
    )
    sc = ScenarioSpec(events=evs, force_std=0.7, torque_std=0.05, correlation_time=0.3, roll_damping=0.02, seed=4)
    c = prepare(p, task, sc, "rigid", gains_for(sc, task), "auto")
    env = _loop_python.Environment(c)
    events, par = pack_environment(p, task, sc, c.r_bar, c.h)
    dist = np.concatenate([env.dist_f, env.dist_t])
    rng = np.random.default_rng(9)
    Fe = np.empty(6)
    for t in (0.2, 0.7, 1.7, 2.5):
        R, w = exp_so3(rng.standard_normal(3)), rng.standard_normal(3)
        before = c.rng.bit_generator.state
        want = env.wrench(t, FrameState(np.zeros(3), R, np.zeros(3), w))
        c.rng.bit_generator.state = before
        normals = c.rng.standard_normal(6)  # the six normals env.wrench drew
        assert env_wrench(t, R, w, events, par, dist, normals, 0, Fe) == 6
        np.testing.assert_allclose(Fe, want, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(dist, np.concatenate([env.dist_f, env.dist_t]), rtol=1e-14, atol=1e-15)
    assert np.any(Fe[3:] != 0.0) and par.active and events.shape[0] == 3


def test_one_normal_stream_whatever_the_block_size():
    """The compiled loop draws its normals in blocks; numpy's stream does not depend on the block size."""
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    small = np.concatenate([a.standard_normal(3) for _ in range(2000)] + [a.standard_normal(12)])
    big = np.concatenate([b.standard_normal(5000), b.standard_normal(1012)])
    np.testing.assert_array_equal(small, big)


def test_each_kind_triple_has_its_own_loop_variant():
    """One loop per (law, allocator, plant), holding that kind's step, and its own name (so its own cache file)."""
    names = set()
    for law in (LAW_SE3, LAW_S2Q):
        for alloc in (ALLOC_PYTHON, ALLOC_DUAL, ALLOC_CLOSED_FORM):
            for quads in (False, True):
                loop = loop_for(law, alloc, quads)
                assert loop is loop_for(law, alloc, quads)
                g = loop.py_func.__globals__
                assert g["_step"] is STEPS[step_index(law, alloc)] and g["_QUADS"] is quads
                names.add(loop.py_func.__qualname__)
    assert len(names) == 12 and len({s.py_func for s in STEPS}) == 6


_CACHED_RUN = """
import dataclasses, sys
from numba.core import event
from smqtool.io import load_design
from smqtool.simulation import simulate
from smqtool.simulation.scenario.reader import load_scenario
from smqtool.trajectory.tasks.task import load_task
compiled = []
class Rec(event.Listener):
    def on_start(self, e):
        compiled.append(e.data["dispatcher"].py_func.__qualname__)
    def on_end(self, e):
        pass
event.register("numba:compile", Rec())
sc = dataclasses.replace(load_scenario("s3q-rectangle-lab"), duration=0.2)
simulate(load_design("s3q-prototype").platform, load_task("s3q-rectangle"), sc, plant="rigid")
print(" ".join(compiled))
"""


def test_loop_variant_is_loaded_from_numbas_cache_in_a_new_process():
    """After this process ran the S3Q / dual / rigid loop (compiled and cached), a new process compiles none of it."""
    sc = dataclasses.replace(load_scenario("s3q-rectangle-lab"), duration=0.2)
    simulate(load_design("s3q-prototype").platform, load_task("s3q-rectangle"), sc, plant="rigid")
    out = subprocess.run([sys.executable, "-c", _CACHED_RUN], capture_output=True, text=True, check=True)
    compiled = out.stdout.split()
    assert not [n for n in compiled if "run_loop" in n or "integrate" in n or "step" in n], compiled
