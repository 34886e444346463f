"""The reduced barrier allocator (Section IV-B) against the reference SOCP, on every rank-6 design.

Tolerances (acceptance of issue 4): Lambda within 1e-5 relative and cost within
1e-6 relative of the SOCP (Clarabel at 1e-10 tolerances), constraint
violations <= 1e-9, and the same feasibility verdicts, including on wrenches
that the support function certifies infeasible.
"""

import numpy as np
import pytest

from smqtool.allocation import allocate, allocate_batch, make_allocator
from smqtool.allocation.barrier import BarrierAllocator
from smqtool.allocation.socp_clarabel import ClarabelAllocator
from smqtool.errors import ArgumentError
from smqtool.io import load_design
from smqtool.wrenchset.support import support
from tests.allocation.conftest import (
    assert_all_infeasible,
    assert_allocation_valid,
    feasible_wrenches,
    infeasible_wrenches,
    rel_err,
)

RANK6 = ["s3q-prototype", "s3q-tilted", "s4q-square", "s6q-hexagon"]
N_FEASIBLE = 1200  # per design (plus 300 near hover)


def _socp_arrays(p, W):
    ref = ClarabelAllocator(p)
    R = [ref.solve(U) for U in W]
    feas = np.array([r.feasible for r in R])
    L = np.array([r.Lambda if r.feasible else np.zeros((p.n, 3)) for r in R])
    cost = np.array([r.cost for r in R])
    return feas, L, cost


@pytest.mark.parametrize("name", RANK6)
def test_matches_socp_on_random_feasible_wrenches(name, rng):
    p = load_design(name).platform
    W = np.vstack(
        [
            feasible_wrenches(p, rng, N_FEASIBLE),
            p.G() + rng.normal(size=(300, 6)) * np.r_[2.0, 2.0, 2.0, 0.3, 0.3, 0.3],
        ]
    )
    b = allocate_batch(p, W, solver="barrier")
    feas, L, cost = _socp_arrays(p, W)
    assert feas[:N_FEASIBLE].all()
    np.testing.assert_array_equal(b.feasible, feas)
    ok = feas
    assert rel_err(b.Lambda[ok], L[ok]).max() < 1e-5
    assert (np.abs(b.cost[ok] - cost[ok]) / cost[ok]).max() < 1e-6
    # the test set must exercise the constraints, not only the unconstrained shortcut
    active = (b.thrust_use[ok] > 1 - 1e-6) | (b.tilt_use[ok] > 1 - 1e-6)
    assert active.any(axis=1).sum() >= 200


@pytest.mark.parametrize("name", RANK6)
def test_returned_solutions_violate_constraints_by_at_most_1e_9(name, rng):
    p = load_design(name).platform
    alloc = BarrierAllocator(p)
    for U in feasible_wrenches(p, rng, 300):
        r = alloc.solve(U)
        assert r.feasible and r.solver == "barrier"
        assert r.violation.max() <= 1e-9, r.violation
        assert_allocation_valid(p, U, r.Lambda, eq=1e-9, cone=1e-9)


@pytest.mark.parametrize("name", RANK6)
def test_agrees_on_certainly_infeasible_wrenches(name, rng):
    p = load_design(name).platform
    W, w = infeasible_wrenches(p, rng, 300)
    assert np.all(np.sum(w * W, axis=1) > support(p, w))  # independent certificate
    b = allocate_batch(p, W, solver="barrier")
    assert_all_infeasible(b)
    feas, _, _ = _socp_arrays(p, W[:100])
    assert not feas.any()
    r = BarrierAllocator(p).solve(W[0])
    assert not r.feasible and r.status_text.startswith("infeasible (Phase I")


@pytest.mark.parametrize("name", RANK6)
def test_single_calls_equal_batch_and_warm_starts_do_not_change_the_answer(name, rng):
    p = load_design(name).platform
    # a smooth wrench orbit around hover (like a trajectory), half of it pressing on limits
    t = np.linspace(0, 2 * np.pi, 200)
    W = p.G() + np.outer(np.cos(t), [6.0, 0, 0, 0, 0.8, 0]) + np.outer(np.sin(t), [0, 6.0, 0, -0.8, 0, 0.3])
    b = allocate_batch(p, W, solver="barrier")
    warm = make_allocator(p, "barrier")
    for k, U in enumerate(W):
        r = warm.solve(U)
        assert r.feasible == b.feasible[k]
        if r.feasible:
            assert np.linalg.norm(r.Lambda - b.Lambda[k]) <= 1e-7 * np.linalg.norm(b.Lambda[k])
            np.testing.assert_allclose(r.tilt, b.tilt[k], atol=1e-7)
            np.testing.assert_allclose(r.thrust_use, b.thrust_use[k], atol=1e-9)
    # an explicit warm start (a previous allocation) gives the same optimum
    k = int(np.flatnonzero(b.feasible)[len(t) // 3])
    r0 = allocate(p, W[k], solver="barrier", warm_start=b.Lambda[k - 1])
    assert np.linalg.norm(r0.Lambda - b.Lambda[k]) <= 1e-7 * np.linalg.norm(b.Lambda[k])


def test_hover_is_the_unconstrained_minimum_norm_solution():
    p = load_design("s3q-prototype").platform
    r = allocate(p, p.G(), solver="barrier")
    assert r.iterations == 0 and "unconstrained" in r.reason
    np.testing.assert_allclose(r.Lambda, np.tile([0, 0, p.mbar * p.gravity / 3], (3, 1)), atol=1e-12)


def test_extreme_point_of_the_set_is_solved_exactly_by_the_active_set_step():
    p = load_design("s3q-prototype").platform
    # every quadrotor at full thrust along its axis: the extreme point of the set in -e3 force
    L0 = p.max_thrust[:, None] * p.p
    r = BarrierAllocator(p).solve(-(p.B @ L0.ravel()))
    assert r.feasible and r.solver == "barrier" and r.violation.max() <= 1e-9
    np.testing.assert_allclose(r.Lambda, L0, atol=1e-9)
    assert set(r.active) == {f"q{i}:thrust" for i in (1, 2, 3)}


@pytest.mark.parametrize("name", ["s3q-prototype", "s6q-hexagon"])
def test_wrenches_on_the_boundary_agree_with_the_socp_and_say_how_they_were_solved(name):
    """Support points (exactly on the boundary of the set): no strictly feasible start exists."""
    from smqtool.wrenchset.support import support_point

    p = load_design(name).platform
    rng = np.random.default_rng(3)
    W = support_point(p, rng.normal(size=(60, 6)))
    alloc, ref = BarrierAllocator(p), ClarabelAllocator(p)
    handed = undecided = 0
    for U in W:
        r, s = alloc.solve(U), ref.solve(U)
        undecided += r.status == "undecided"
        assert r.feasible == s.feasible or r.status == "undecided"
        if r.solver == "socp":
            handed += 1
            assert "boundary" in r.reason or "failed" in r.reason or "missed" in r.reason
        if r.feasible:
            assert np.linalg.norm(r.Lambda - s.Lambda) <= 1e-5 * np.linalg.norm(s.Lambda)
            # hand-overs count only when polished or within the documented tolerances
            assert_allocation_valid(p, U, r.Lambda, eq=1e-9 * max(1, np.abs(U).max()), cone=1e-9)
    assert handed > 0 and undecided <= len(W) // 2, (handed, undecided)
    b = allocate_batch(p, W, solver="barrier")
    assert b.solver == "barrier+socp" and (b.feasible | b.undecided).all() and b.undecided.sum() == undecided


def test_rank5_design_is_refused():
    p = load_design("collinear-3q").platform
    with pytest.raises(ArgumentError, match="rank"):
        BarrierAllocator(p)
    with pytest.raises(ArgumentError, match="rank"):
        allocate(p, p.G(), solver="barrier")


def test_nan_wrench_is_refused():
    p = load_design("s3q-prototype").platform
    with pytest.raises(ArgumentError, match="NaN"):
        BarrierAllocator(p).solve([0, 0, np.nan, 0, 0, 0])


@pytest.mark.parametrize("name", RANK6)
def test_the_papers_barrier_alone_matches_the_socp(name, rng):
    """exact=False: no active-set step, no KKT polish; barrier to eps = 1e-10 (normalised)."""
    p = load_design(name).platform
    W = feasible_wrenches(p, rng, 300)
    alloc = BarrierAllocator(p, exact=False)
    feas, L, cost = _socp_arrays(p, W)
    R = [alloc.solve(U) for U in W]
    assert all(r.feasible for r in R)
    Lb = np.array([r.Lambda for r in R])
    assert rel_err(Lb, L).max() < 1e-5
    assert (np.abs(np.array([r.cost for r in R]) - cost) / cost).max() < 1e-6
    assert max(r.violation.max() for r in R) <= 1e-9
    assert sum(r.iterations > 0 for r in R) >= 50  # the barrier really ran
    assert not any("active-set" in r.reason or "polish" in r.reason for r in R)


@pytest.mark.parametrize("name", RANK6)
def test_one_allocator_over_unrelated_wrenches_keeps_a_sane_warm_start(name, rng):
    """Every way a solve can end leaves a finite warm start; no spurious hand-overs to the SOCP."""
    p = load_design(name).platform
    alloc = make_allocator(p, "barrier")
    good = feasible_wrenches(p, rng, 400)
    bad = infeasible_wrenches(p, rng, 50)[0]
    W = np.vstack([good, bad])
    order = rng.permutation(len(W))
    for k in order:
        r = alloc.solve(W[k])
        if k < len(good):
            assert r.feasible and r.solver == "barrier", r.status
        else:  # Phase I may hand hard infeasible cases to the SOCP; the verdict must hold
            assert not r.feasible
        assert np.all(np.isfinite(alloc._warm))
