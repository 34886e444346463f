"""Time scaling at the hover edge (issue 22, item 3): a verdict within 20 s of CPU, by a scale-free rule.

A design that lifts exactly its weight can hover, but any lateral force costs lift it does not
have: beta_max = 0 wherever the rectangle accelerates. Before the rule of docs/conventions.md §7.3
the bisection converged on the solvers' tolerance (alpha = 90.6), the retimed task did not certify
at 200,000 dense points, six times, and time_scale raised SolverError ("bisection inconsistent")
after about 4 min of CPU.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from smqtool.allocation.socp_clarabel import ClarabelAllocator
from smqtool.io.loader import parse_design
from smqtool.trajectory.certify import certify
from smqtool.trajectory.feasibility import STATIC_RTOL, actuated_wrench, interior_point, static_inside
from smqtool.trajectory.status import Limit, ScaleStatus
from smqtool.trajectory.tasks.task import load_task
from smqtool.trajectory.time_scaling import BELOW_FACTOR, time_scale
from tests import edge_designs as E

CPU_BUDGET_S = 20.0


def _platform(text: str):
    import yaml

    return parse_design(yaml.safe_load(text), "edge.yaml").platform


def _lift_factor(f: float, gravity_scale: float = 1.0, mass_scale: float = 1.0, length_scale: float = 1.0) -> str:
    """The S3Q prototype with its total lift f x its weight (vertical axes, CoM on the centroid), scaled."""
    w = E._prototype_weight() * gravity_scale * mass_scale
    return E._text(
        "lift",
        "lift factor",
        [(length_scale * x, length_scale * y, z) for x, y, z in E._TRIANGLE],
        gravity=E._G * gravity_scale,
        frame_mass=E._FRAME_MASS * mass_scale,
        frame_j=tuple(j * mass_scale * length_scale**2 for j in E._FRAME_J),  # type: ignore[arg-type]
        quad_mass=E._QUAD_MASS * mass_scale,
        quad_j=tuple(j * mass_scale for j in E._QUAD_J),  # type: ignore[arg-type]
        thrust=f * w / 3,
    )


def test_hover_edge_time_scale_is_impossible_within_the_cpu_budget_with_the_proving_sample():
    p = _platform(E.hover_edge())
    tk = load_task("s3q-rectangle")
    t0 = time.process_time()
    ts = time_scale(p, tk, rate=100.0)
    cpu = time.process_time() - t0
    assert cpu <= CPU_BUDGET_S, f"{cpu:.1f} s CPU"
    assert ts.status is ScaleStatus.IMPOSSIBLE and math.isinf(ts.alpha)
    assert "no time scale can help" in ts.reason and "at the limit" in ts.reason
    # the sample named proves it: it moves, its static part is feasible (reference SOCP) and the point
    # STATIC_RTOL further out from the interior point c is not
    W = actuated_wrench(p, tk, np.array([ts.limiting_time]))
    assert np.abs(W.U_dyn[0]).max() > 1e-9 * (1 + np.abs(W.U_static[0]).max())  # time_scale's "moving"
    ref = ClarabelAllocator(p)
    c = interior_point(p)
    assert ref.solve(W.U_static[0]).feasible
    assert not ref.solve(c + (1 + STATIC_RTOL) * (W.U_static[0] - c)).feasible


@pytest.mark.parametrize(("f", "scaled"), [(1 + 2e-6, True), (1 + 2e-7, False), (1.0, False)])
def test_the_static_limit_rule_sits_where_it_is_documented(f, scaled):
    """Vertical axes: c + (1 + rho)(G - c) is feasible iff f >= 2 (1 + rho) / (2 + rho) ~ 1 + rho / 2."""
    p = _platform(_lift_factor(f))
    tk = load_task("s3q-rectangle")
    ts = time_scale(p, tk, samples=241)
    assert (ts.status is ScaleStatus.SCALED) == scaled, ts.reason
    if scaled:  # a large alpha, checked as always: it certifies, BELOW_FACTOR alpha does not
        assert ts.alpha > 2 and ts.check is not None and ts.check.certified and ts.below_certified is False
        assert BELOW_FACTOR < 1


@pytest.mark.parametrize("gravity_scale", [1e-3, 1.0, 1e3])
def test_static_inside_is_scale_free(gravity_scale):
    """The same verdicts for the design with forces scaled by 1e-3 and 1e3 (gravity and thrust together)."""
    got = []
    for f in (1 + 2e-6, 1 + 2e-7):
        p = _platform(_lift_factor(f, gravity_scale))
        got.append(bool(static_inside(p, p.G()[None, :], "auto")[0]))
    assert got == [True, False]


def test_hover_edge_certification_calls_the_moving_samples_infeasible_at_any_speed():
    p = _platform(E.hover_edge())
    c = certify(p, load_task("s3q-rectangle"), samples=241)
    assert not c.certified
    moving = ~c.feasible
    assert np.all(np.isinf(c.slowdown[moving])) and np.all(c.static_feasible)
    assert c.worst.limit is Limit.INFEASIBLE and "at the limit" in c.worst.reason


def test_hover_edge_may_hover_still():
    """The rule is about motion: a hover task (U_dyn = 0) is 'static' and its certificate is unchanged."""
    p = _platform(E.hover_edge())
    assert time_scale(p, load_task("s3q-hover"), samples=21).status is ScaleStatus.STATIC


@pytest.mark.parametrize(
    ("task", "mass_scale", "length_scale"),
    [
        ("s3q-rectangle", 1e-3, 1.0),
        ("s3q-rectangle", 1e3, 1.0),
        ("s3q-rectangle", 1.0, 1e-3),
        ("s3q-rectangle", 1.0, 1e3),
        ("s3q-rectangle-aggressive", 1e-3, 1.0),
        ("s3q-rectangle-aggressive", 1e3, 1.0),
        ("s3q-figure-eight", 1e-3, 1.0),
        ("s3q-figure-eight", 1e3, 1.0),
    ],
)
def test_time_scale_is_invariant_under_mass_and_length_scaling(task, mass_scale, length_scale):
    """Masses x s_m (thrust with them): U_static, U_dyn and the set scale alike, so beta_max does not change;
    lengths x s (inertia x s^2): the CoM rectangle at level attitude asks for no torque, so alpha does not change.
    To 1e-9 relative: the tolerances inside time scaling are relative (measured: 2e-13)."""
    tk = load_task(task)
    ref = time_scale(_platform(_lift_factor(1.1)), tk, samples=241)
    got = time_scale(_platform(_lift_factor(1.1, mass_scale=mass_scale, length_scale=length_scale)), tk, samples=241)
    assert ref.status is got.status is ScaleStatus.SCALED
    assert got.alpha == pytest.approx(ref.alpha, rel=1e-9)
    assert got.limiting_time == pytest.approx(ref.limiting_time, abs=1e-9)


@pytest.mark.parametrize("mass_scale", [1e-3, 1e3])
def test_the_static_limit_rule_is_scale_free_end_to_end(mass_scale):
    tk = load_task("s3q-rectangle")
    for f, status in ((1 + 2e-6, ScaleStatus.SCALED), (1 + 2e-7, ScaleStatus.IMPOSSIBLE)):
        assert time_scale(_platform(_lift_factor(f, mass_scale=mass_scale)), tk, samples=241).status is status


def test_probe_allocates_each_distinct_wrench_once_with_the_same_verdicts(monkeypatch):
    """Repeated rows (constant attitude, straight stretches) go to the allocator once."""
    import smqtool.trajectory.feasibility as F

    p = _platform(E.hover_edge())
    W = actuated_wrench(p, load_task("s3q-rectangle"), np.linspace(0.0, 24.0, 2401))
    rows: list[int] = []
    orig = F.allocate_batch

    def counting(platform, U, solver="auto"):
        rows.append(np.asarray(U).shape[0])
        return orig(platform, U, solver)

    monkeypatch.setattr(F, "allocate_batch", counting)
    got = F.probe(p, W.U, "auto")
    distinct = np.unique(W.U, axis=0).shape[0]
    assert distinct < W.U.shape[0] / 2 and rows[0] == distinct
    np.testing.assert_array_equal(got, F._probe_rows(p, W.U, "auto"))


def test_a_reference_solver_failure_at_the_edge_is_decided_by_the_default_solver():
    """--solver socp at the hover edge: Clarabel stops with NumericalError on U = [0, 1 mN, -22.66 N, 0, 0, 0]
    (just outside 𝒰); certify and time_scale raised SolverError (exit 3). The default solver decides those rows."""
    p = _platform(E.hover_edge())
    tk = load_task("s3q-rectangle")
    c = certify(p, tk, samples=241, solver="socp")
    assert not c.certified and "socp" in c.allocation.solver and "dual" in c.allocation.solver
    assert time_scale(p, tk, samples=241, solver="socp").status is ScaleStatus.IMPOSSIBLE


def test_allocate_decided_says_could_not_decide_when_both_solvers_fail(monkeypatch):
    import smqtool.trajectory.feasibility as F
    from smqtool.errors import SolverError

    def failing(platform, U, solver="auto"):
        raise SolverError(f"forced failure of {solver}")

    monkeypatch.setattr(F, "allocate_batch", failing)
    p = _platform(E.hover_edge())
    with pytest.raises(SolverError, match="'socp' and 'auto'"):
        F.allocate_decided(p, np.zeros((2, 6)), "socp")
    assert not F.probe(p, np.zeros((2, 6)), "socp").any()  # probes stay conservative


def test_the_below_factor_check_stops_at_an_infeasible_point_near_the_limiting_sample(monkeypatch):
    """The check that BELOW_FACTOR alpha does NOT certify looks near the limiting sample first (50 quadrotors
    on a 0.1 mm circle with the barrier solver: 40 s of CPU on the whole grid's infeasible wrenches before)."""
    import smqtool.trajectory.time_scaling as T

    p = _platform(E.tiny_circle_50())
    tk = load_task("s3q-rectangle")
    rows: list[int] = []
    orig = T.feasible_flags

    def counting(platform, W, solver):
        rows.append(W.U.shape[0])
        return orig(platform, W, solver)

    ts = time_scale(p, tk, samples=2401)
    assert ts.status is ScaleStatus.SCALED and ts.below_certified is False
    monkeypatch.setattr(T, "feasible_flags", counting)
    below = tk.retimed(ts.alpha * BELOW_FACTOR)
    assert T._certified(p, below, 2401, "auto", BELOW_FACTOR * ts.limiting_time * ts.alpha) is False
    assert sum(rows) <= T._NEAR
    # the same verdicts as the whole grid, also where it certifies
    assert T._certified(p, below, 2401, "auto") is False
    assert T._certified(p, tk.retimed(ts.alpha), 2401, "auto", ts.limiting_time * ts.alpha) is True


def test_allocate_decided_of_repeated_rows_is_the_row_by_row_allocation():
    from smqtool.allocation.batch import allocate_batch
    from smqtool.trajectory.feasibility import allocate_decided

    p = _platform(E.line_50())
    W = actuated_wrench(p, load_task("s3q-rectangle"), np.linspace(0.0, 24.0, 481))
    assert np.unique(W.U, axis=0).shape[0] < W.U.shape[0] / 2
    got, ref = allocate_decided(p, W.U, "auto"), allocate_batch(p, W.U, "auto")
    for name in ("feasible", "Lambda", "cost", "thrust_use", "tilt_use", "tilt"):
        np.testing.assert_allclose(getattr(got, name), getattr(ref, name), rtol=1e-9, atol=1e-12, err_msg=name)
    np.testing.assert_array_equal(got.U, W.U)


def test_a_search_that_fell_short_is_corrected_by_the_local_slowdown(monkeypatch):
    """If min_t beta_max came out 4x too large (alpha half the true one), stepping by ALPHA_MARGIN six times
    ended in SolverError ('bisection inconsistent'); a step by the retimed task's largest local slow-down
    reaches a certified alpha within ALPHA_MARGIN-ish of the true one."""
    import smqtool.trajectory.time_scaling as T
    from smqtool.io.loader import load_design

    p = load_design("s3q-prototype").platform
    tk = load_task("s3q-hover-aggressive")
    ref = time_scale(p, tk, samples=200)
    orig = T._by_rays

    def short(*args):
        lo, k = orig(*args)
        return 4.0 * lo, k

    monkeypatch.setattr(T, "_by_rays", short)
    ts = time_scale(p, tk, samples=200)
    assert ts.status is ScaleStatus.SCALED and ts.check is not None and ts.check.certified
    assert ref.alpha <= ts.alpha <= ref.alpha * 1.01
