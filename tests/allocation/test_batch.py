"""The batch API and solver choice: shapes, infeasible rows, consistency with single calls."""

import numpy as np
import pytest

from smqtool.allocation import SOLVERS, BatchAllocation, allocate, allocate_batch, choose_solver, make_allocator
from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.errors import ArgumentError
from smqtool.io import bundled_designs, load_design
from tests.allocation.conftest import feasible_wrenches, infeasible_wrenches, rel_err

AUTO = {
    "s2q-prototype": "closed-form",
    "s3q-prototype": "dual",
    "s3q-tilted": "dual",
    "s4q-square": "dual",
    "s6q-hexagon": "dual",
    "collinear-3q": "dual",
    "s8q-octagon": "dual",
}


def test_auto_picks_the_fastest_valid_solver():
    assert set(AUTO) == set(bundled_designs())
    for name, solver in AUTO.items():
        assert choose_solver(load_design(name).platform) == solver
        assert make_allocator(load_design(name).platform).name == solver


@pytest.mark.parametrize("name", bundled_designs())
def test_batch_fields_and_single_call_consistency(name, rng):
    p = load_design(name).platform
    good = feasible_wrenches(p, rng, 40)
    bad, _ = infeasible_wrenches(p, rng, 10)
    W = np.vstack([good, bad])
    b = allocate_batch(p, W)
    assert isinstance(b, BatchAllocation) and b.solver == AUTO[name] and b.m == 50
    m, n = W.shape[0], p.n
    assert b.U.shape == (m, 6) and b.feasible.shape == (m,) and b.Lambda.shape == (m, n, 3)
    assert b.cost.shape == (m,) and b.thrust_use.shape == b.tilt_use.shape == b.tilt.shape == (m, n)
    assert b.feasible[:40].all() and not b.feasible[40:].any()
    # infeasible rows: zeros and +inf cost (documented)
    assert not b.Lambda[40:].any() and not b.thrust_use[40:].any() and not b.tilt[40:].any()
    assert np.isinf(b.cost[40:]).all()
    # derived figures agree with Lambda
    L = b.Lambda[:40]
    np.testing.assert_allclose(b.cost[:40], 0.5 * np.sum(L**2, axis=(1, 2)), rtol=1e-12)
    np.testing.assert_allclose(b.thrust_use[:40], np.linalg.norm(L, axis=2) / p.max_thrust, rtol=1e-12)
    nrm = np.linalg.norm(L, axis=2)
    cosang = np.sum(L * p.p, axis=2) / np.where(nrm > 0, nrm, 1.0)
    # a quadrotor at zero thrust (the apex of its cone, an exact optimum of the dual solver) has tilt 0
    expect = np.where(nrm > 0, np.arccos(np.clip(cosang, -1, 1)), 0.0)
    np.testing.assert_allclose(b.tilt[:40], expect, atol=1e-6)
    np.testing.assert_allclose(b.tilt_use, b.tilt / p.joint_range)
    # single calls through allocate() give the same answers
    for k in (0, 7, 39):
        r = allocate(p, W[k])
        assert r.feasible and r.solver == AUTO[name]
        np.testing.assert_allclose(r.Lambda, b.Lambda[k], atol=1e-9 * p.max_thrust.max())
    assert not allocate(p, W[45]).feasible


@pytest.mark.parametrize("solver", ["socp", "dual"])
def test_batches_on_the_rank5_design_match_cvxpy(solver, rng):
    p = load_design("collinear-3q").platform
    W = feasible_wrenches(p, rng, 30)
    b = allocate_batch(p, W, solver=solver)
    ref = np.array([SocpAllocator(p).solve(U).Lambda for U in W])
    assert b.feasible.all() and rel_err(b.Lambda, ref).max() < 1e-4


def test_every_solver_agrees_on_hover_of_the_s3q():
    p = load_design("s3q-prototype").platform
    ok = [s for s in SOLVERS if s != "closed-form"]
    Ls = [allocate(p, p.G(), solver=s).Lambda for s in ok]
    for L in Ls[1:]:
        np.testing.assert_allclose(L, Ls[0], atol=1e-7)


@pytest.mark.parametrize(
    ("U", "match"),
    [(np.zeros((3, 5)), "shape"), (np.full((2, 6), np.nan), "NaN"), (np.zeros((2, 3, 6)), "shape")],
)
def test_bad_wrench_arrays_are_refused(U, match):
    with pytest.raises(ArgumentError, match=match):
        allocate_batch(load_design("s3q-prototype").platform, U)


def test_unknown_and_inapplicable_solvers_are_refused():
    p = load_design("s3q-prototype").platform
    with pytest.raises(ArgumentError, match="unknown solver"):
        allocate_batch(p, p.G()[None], solver="magic")
    with pytest.raises(ArgumentError, match="closed-form"):
        allocate_batch(p, p.G()[None], solver="closed-form")
    with pytest.raises(ArgumentError, match="rank"):
        make_allocator(load_design("collinear-3q").platform, "barrier")


def test_a_single_wrench_is_accepted_as_a_batch_of_one():
    p = load_design("s3q-prototype").platform
    b = allocate_batch(p, p.G())
    assert b.m == 1 and b.feasible[0]


@pytest.mark.parametrize("name", bundled_designs())
def test_auto_and_socp_agree_on_feasibility_just_inside_and_just_outside_the_set(name):
    """Points 1e-4 of the way inside / outside the boundary along rays from hover (G is inside)."""
    from smqtool.allocation.socp_clarabel import ClarabelAllocator
    from smqtool.model.actuation import analyse_actuation
    from smqtool.wrenchset.support import support_point

    p = load_design(name).platform
    rng = np.random.default_rng(11)
    N = analyse_actuation(p).unactuated
    w = rng.normal(size=(80, 6))
    w -= (w @ N) @ N.T
    S = support_point(p, w)
    ref = ClarabelAllocator(p)
    for eps, expect in ((1e-4, True), (-1e-4, False)):
        W = p.G() + (S - p.G()) * (1 - eps)
        b = allocate_batch(p, W)
        assert (b.feasible == expect).all()
        assert all(ref.solve(U).feasible == expect for U in W[:40])


def test_parallel_and_single_thread_batches_agree_and_the_thread_count_is_restored():
    import numba

    from smqtool.allocation.batch import PARALLEL_MIN

    p = load_design("s3q-prototype").platform
    rng = np.random.default_rng(4)
    W = p.G() + rng.normal(size=(PARALLEL_MIN, 6)) * np.r_[3.0, 3.0, 3.0, 0.5, 0.5, 0.5]
    before = numba.get_num_threads()
    big = allocate_batch(p, W)  # all threads
    small = allocate_batch(p, W[:1000])  # one thread
    assert numba.get_num_threads() == before
    np.testing.assert_array_equal(big.feasible[:1000], small.feasible)
    np.testing.assert_allclose(big.Lambda[:1000], small.Lambda, atol=1e-12)
    assert big.feasible.mean() > 0.5 and (~big.feasible).any()
