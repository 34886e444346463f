"""The S2Q closed form (Section V-C) against the reference SOCP and the paper's case formula."""

import numpy as np
import pytest

from smqtool.allocation import allocate, allocate_batch, choose_solver
from smqtool.allocation.closed_form import RANGE_ATOL, ClosedFormAllocator, closed_form_eligible
from smqtool.allocation.socp_clarabel import ClarabelAllocator
from smqtool.errors import ArgumentError
from smqtool.io import load_design
from tests.allocation.conftest import feasible_wrenches, infeasible_wrenches, rel_err
from tests.helpers import make_platform


def _rotated_s2q():
    """An S2Q whose bar runs diagonally in the horizontal plane, joint axes perpendicular to it but tilted."""
    e = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    side = np.array([-1.0, 1.0, 0.0]) / np.sqrt(2)
    axes = np.array([np.cos(0.2) * np.array([0, 0, 1.0]) + np.sin(0.2) * side] * 2)
    return make_platform(np.array([-0.5 * e, 0.6 * e]), joint_axes=axes, masses=np.array([0.6, 0.7]))


def _s2q_designs():
    return [load_design("s2q-prototype").platform, _rotated_s2q()]


@pytest.mark.parametrize("k", [0, 1])
def test_matches_socp_on_random_feasible_wrenches(k, rng):
    p = _s2q_designs()[k]
    assert closed_form_eligible(p) is None
    W = np.vstack([feasible_wrenches(p, rng, 1200), p.G() + rng.normal(size=(300, 6)) * np.r_[2, 2, 2, 0, 0.3, 0.3]])
    # the near-hover samples must stay in range(B): drop their unactuated component
    from smqtool.model.actuation import analyse_actuation

    N = analyse_actuation(p).unactuated
    W[1200:] -= (W[1200:] @ N) @ N.T
    b = allocate_batch(p, W, solver="closed-form")
    ref = ClarabelAllocator(p)
    R = [ref.solve(U) for U in W]
    feas = np.array([r.feasible for r in R])
    assert feas[:1200].all()
    np.testing.assert_array_equal(b.feasible, feas)
    L = np.array([r.Lambda for r, f in zip(R, feas, strict=True) if f])
    c = np.array([r.cost for r, f in zip(R, feas, strict=True) if f])
    assert rel_err(b.Lambda[feas], L).max() < 1e-5
    assert (np.abs(b.cost[feas] - c) / c).max() < 1e-6
    # constraint violations of returned solutions, recomputed here
    cf = ClosedFormAllocator(p)
    for U in W[:300]:
        r = cf.solve(U)
        assert r.violation.max() <= 1e-9
        assert np.abs(p.B @ r.Lambda.ravel() + U).max() <= 1e-9


@pytest.mark.parametrize("k", [0, 1])
def test_agrees_on_certainly_infeasible_wrenches(k, rng):
    p = _s2q_designs()[k]
    for in_range in (True, False):
        W, _ = infeasible_wrenches(p, rng, 200, in_range=in_range)
        b = allocate_batch(p, W, solver="closed-form")
        assert not b.feasible.any() and np.isinf(b.cost).all() and not b.Lambda.any()
        ref = ClarabelAllocator(p)
        assert not any(ref.solve(U).feasible for U in W[:60])


def test_unactuated_component_tolerance():
    p = load_design("s2q-prototype").platform
    U = p.G().copy()
    U[3] = 10 * RANGE_ATOL  # roll about the bar (the N^o axis): unactuated, Eq. (16)
    r = allocate(p, U, solver="closed-form")
    assert not r.feasible and "unactuated" in r.reason
    U[3] = 0.1 * RANGE_ATOL
    assert allocate(p, U, solver="closed-form").feasible


def test_matches_the_papers_case_formula():
    """Section V-C, paper sign convention (its u_f is our -u_f, since U = -B Lambda here)."""
    p = load_design("s2q-prototype").platform
    rng = np.random.default_rng(5)
    W = feasible_wrenches(p, rng, 400)
    cf = ClosedFormAllocator(p)
    for U in W:
        r = cf.solve(U)
        L = r.Lambda
        uf1 = -U[0]  # paper's u_f1 = Lambda_11 + Lambda_21
        c = []
        for i in range(2):
            y, z = L[i, 1], L[i, 2]
            a = np.sqrt(np.tan(p.joint_range[i]) ** 2 * z**2 - y**2)
            b = np.sqrt(p.max_thrust[i] ** 2 - y**2 - z**2)
            c.append(min(a, b))
        # the printed cases hold for u_f1 >= 0 (Fig. 5); for u_f1 < 0 they apply mirrored (gamma -> -gamma)
        sgn = 1.0 if uf1 >= 0 else -1.0
        if 0.5 * abs(uf1) <= min(c):
            g = 0.0
        elif c[0] >= c[1]:
            g = sgn * (0.5 * abs(uf1) - c[1])
        else:
            g = sgn * (-0.5 * abs(uf1) + c[0])
        assert abs(L[0, 0] - (0.5 * uf1 + g)) < 1e-9 and abs(L[1, 0] - (0.5 * uf1 - g)) < 1e-9


def test_ineligible_designs_are_refused():
    s3q = load_design("s3q-prototype").platform
    assert "two quadrotors" in closed_form_eligible(s3q)
    with pytest.raises(ArgumentError, match="closed-form"):
        ClosedFormAllocator(s3q)
    leaning = make_platform(np.array([[-0.5, 0, 0], [0.5, 0, 0]]), joint_axes=np.array([[0.1, 0, 1.0], [0, 0, 1.0]]))
    assert "perpendicular" in closed_form_eligible(leaning)
    assert choose_solver(leaning) == "dual"  # rank 5, not eligible: auto falls back to the dual solver
    assert choose_solver(load_design("s2q-prototype").platform) == "closed-form"
