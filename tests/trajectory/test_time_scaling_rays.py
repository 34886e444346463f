"""Ray-based min_t beta_max (trajectory.beta_max) against the reference bisection and the cvxpy SOCP."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.errors import ArgumentError, TaskError
from smqtool.io import load_design
from smqtool.trajectory import time_scaling as ts
from smqtool.trajectory.beta_max import PROBE_RTOL, min_beta_rays
from smqtool.trajectory.feasibility import actuated_wrench, dense_times
from smqtool.trajectory.tasks.reader import bundled_tasks
from smqtool.trajectory.tasks.spec import AttitudeSpec, CircleSpec, RectangleSpec, TaskSpec, TimingSpec
from smqtool.trajectory.tasks.task import Task, build_task, load_task

DESIGNS = ["s3q-prototype", "s2q-prototype", "collinear-3q", "s4q-square"]
SAMPLES = 40  # the search runs on the dense grid (>= 200 Hz) whatever the sample count
RTOL = 1e-6


def _search(design: str, task: Task, method: str):
    """(beta, limiting index, times) or the early TimeScaling, exactly as time_scale searches."""
    p = load_design(design).platform
    user = task.times(samples=SAMPLES)
    dense = dense_times(task, user)
    times = user if dense is None else dense
    W = actuated_wrench(p, task, times)
    early = ts._impossible_at_rest(p, W, "auto")
    if early is not None:
        return early, W, p
    Us, Ud = W.U_static, W.U_dyn
    active = np.flatnonzero(np.abs(Ud).max(axis=1) > 1e-9 * (1.0 + np.abs(Us).max(axis=1)))
    if active.size == 0:
        return "no motion", W, p
    if method == "rays":
        found = ts._by_rays(p, Us, Ud, active, times, "auto")
        assert found is not None, "rays should apply to every bundled design"
    else:
        found = ts._by_bisection(p, Us, Ud, active, times, "auto")
    return found, W, p


def _compare(design: str, task: Task) -> None:
    new, W, p = _search(design, task, "rays")
    old, _, _ = _search(design, task, "bisection")
    if not isinstance(new, tuple):
        assert type(new) is type(old)
        if isinstance(new, ts.TimeScaling):
            assert (new.status, new.alpha) == (old.status, old.alpha)
        return
    assert isinstance(old, tuple), f"{task.name} on {design}: rays {new}, bisection {old}"
    (b_new, k_new), (b_old, _k_old) = new, old
    # bisection: b_old in [beta* (1 - 1e-6), beta*]; rays: b_new in [beta* (1 - PROBE_RTOL - 1e-9), beta*]
    assert b_new == pytest.approx(b_old, rel=RTOL), f"{task.name} on {design}"
    assert b_new >= b_old * (1 - 2 * PROBE_RTOL)
    # independent check at the limiting sample: the reference SOCP on both sides of beta
    ref = SocpAllocator(p)
    Us, Ud = W.U_static[k_new], W.U_dyn[k_new]
    assert ref.solve(Us + b_new * (1 - 1e-5) * Ud).feasible
    assert not ref.solve(Us + b_new * (1 + 1e-4) * Ud).feasible


def _flies(design: str, name: str) -> bool:
    """Whether the design accepts the task (tool-tip tasks need a tool tip, pointing needs rank 5)."""
    try:
        actuated_wrench(load_design(design).platform, load_task(name), np.zeros(1))
    except TaskError:
        return False
    return True


def _pairs() -> list[tuple[str, str]]:
    """Every bundled task on every design that accepts it."""
    return [(d, t) for t in bundled_tasks() for d in DESIGNS if _flies(d, t)]


@pytest.mark.parametrize(("design", "name"), _pairs())
def test_rays_match_bisection_on_bundled_tasks(design, name):
    _compare(design, load_task(name))


def _random_task(rng: np.random.Generator, k: int) -> Task:
    timing = TimingSpec("ramp", float(rng.uniform(0.3, 1.0)))
    center = np.array([0.0, 0.0, -1.0])
    if k % 2 == 0:
        traj = CircleSpec(center, float(rng.uniform(0.3, 1.5)), 1.0, float(rng.uniform(-3, 3)), 1, 6.0, timing)
    else:
        sides = rng.uniform(0.5, 2.0, size=2)
        traj = RectangleSpec(center, sides, float(0.2 * sides.min()), 1.0, -1, float(rng.uniform(5, 10)), timing)
    ypr = np.array([rng.uniform(-3, 3), rng.uniform(-0.2, 0.2), 0.0])
    return build_task(TaskSpec(f"random-{k}", "", "com", AttitudeSpec(ypr), traj, None, "random.yaml"))


@pytest.mark.parametrize("k", range(4))
def test_rays_match_bisection_on_random_tasks(k):
    rng = np.random.default_rng(1300 + k)
    _compare(DESIGNS[k % 2], _random_task(rng, k))


def test_time_scale_by_rays_and_by_bisection_agree_end_to_end():
    p = load_design("s3q-prototype").platform
    tk = load_task("s3q-rectangle")
    a = ts.time_scale(p, tk, samples=200)
    b = ts._time_scale(p, tk, 200, None, "auto", "bisection")
    assert a.status == b.status == "scaled" and a.check.certified and a.below_certified is False
    # alpha = (1 + ALPHA_MARGIN) / sqrt(beta): half the bisection's beta width, relative
    assert a.alpha == pytest.approx(b.alpha, rel=0.5 * RTOL + 1e-9)
    assert a.alpha <= b.alpha * (1 + 1e-9)


def test_ray_bracket_is_certified_and_tight():
    p = load_design("s2q-prototype").platform
    tk = load_task("s2q-circle")
    times = tk.times(samples=400)
    W = actuated_wrench(p, tk, times)
    act = np.flatnonzero(np.abs(W.U_dyn).max(axis=1) > 1e-9)
    r = min_beta_rays(p, W.U_static[act], W.U_dyn[act], "auto")
    assert r is not None and 0 < r.lo <= r.hi <= r.lo * (1 + 1e-8)
    assert r.rays < act.size / 2  # pruning: most samples are settled by the one batch allocation
    assert math.isclose(r.lo, float(ts._by_bisection(p, W.U_static, W.U_dyn, act, times, "auto")[0]), rel_tol=RTOL)


def test_unknown_method_is_an_argument_error():
    with pytest.raises(ArgumentError):
        ts._time_scale(load_design("s3q-prototype").platform, load_task("s3q-hover"), 5, None, "auto", "guess")
