"""Hostile input for every compiled solver (issue 14): extremes, denormals, zeros, huge and tiny magnitudes,
boundary points scaled 1 -+ 1e-9, and a nearly collinear design (sigma_min / sigma_max ~ 5e-7).

Every row is checked independently of the solver (``tests/allocation/hostile.py``): no non-finite
numbers, every feasible row within the documented tolerances (EQ_TOL on (10), CONE_TOL on the cones
and bounds), rows without an allocation filled as documented. Undecided rows are allowed (counted).
A seeded 20,000-wrench version of ``tests/benchmarks/bench_allocation_soak.py``.
"""

import numpy as np
import pytest

from smqtool.allocation import AllocationStatus, allocate, allocate_batch
from smqtool.allocation.closed_form import closed_form_eligible
from smqtool.errors import ArgumentError
from smqtool.io import bundled_designs, load_design
from tests.allocation.hostile import KINDS, bad_rows, check_batch, hostile_wrenches
from tests.helpers import make_platform

M = 20_000


def _near_collinear():
    """Three points on a line written with 6 decimals: x = 0, 0.5, 1.0 and y = 0, 0.000001, 0 (rank 6)."""
    return make_platform(np.array([[0.0, 0.0, 0.0], [0.5, 0.000001, 0.0], [1.0, 0.0, 0.0]]))


def _solvers(p):
    out = ["dual"] + (["barrier"] if p.actuation.rank == 6 else [])
    return out + (["closed-form"] if closed_form_eligible(p) is None else [])


CASES = [(name, s) for name in bundled_designs() for s in _solvers(load_design(name).platform)]
CASES += [("near-collinear", s) for s in ("dual", "barrier")]


@pytest.mark.parametrize(("name", "solver"), CASES)
def test_no_solver_answers_optimal_outside_its_tolerance_on_hostile_wrenches(name, solver):
    p = _near_collinear() if name == "near-collinear" else load_design(name).platform
    W, kinds = hostile_wrenches(p, np.random.default_rng(14), M)
    with np.errstate(over="raise", invalid="raise", divide="raise"):  # no overflow or NaN on the Python side
        b = allocate_batch(p, W, solver=solver)
    counts = check_batch(p, W, b)
    assert bad_rows(counts) == 0, counts
    # undecided only within 1e-9 of the boundary of the set (the "boundary" kind, or rows as close by chance)
    assert counts["undecided"] <= np.sum(kinds == KINDS.index("boundary")), counts
    assert b.feasible.sum() >= M // 20  # the set exercises feasible rows, not only refusals


@pytest.mark.parametrize(
    "U",
    [
        [1e308, 0, -1e308, 0, 0, 0],
        [0, 0, -1e308, 0, 0, 0],
        [0, 1e308, -1e308, 0, 0, 0],
        [1e308] * 6,
        [0, 0, -1e160, 0, 1e150, 0],
        [0, 0, -1e30, 0, 0, 0],
    ],
)
@pytest.mark.parametrize("solver", ["closed-form", "dual"])
def test_s2q_wrenches_beyond_any_thrust_are_infeasible_not_overflowed(U, solver):
    """Before: the closed form answered "optimal" with cost inf (overflow), or refused 1e308 as "NaN"."""
    p = load_design("s2q-prototype").platform
    r = allocate(p, U, solver=solver)
    assert r.status is AllocationStatus.INFEASIBLE and r.reason, r.status_text
    assert np.isinf(r.cost) and not r.feasible
    b = allocate_batch(p, np.array([U], dtype=float), solver=solver)
    assert not b.feasible[0] and np.isposinf(b.cost[0]) and not b.Lambda.any()


@pytest.mark.parametrize("name", ["s3q-prototype", "s6q-hexagon", "s4q-square", "s3q-tilted"])
def test_barrier_batches_survive_tiny_wrenches(name):
    """Before: a barrier batch raised (SystemError from the compiled kernel / a SolverError from its hand-over)."""
    p = load_design(name).platform
    rng = np.random.default_rng(9)
    rows = [np.eye(6)[k] * s * mag for k in range(6) for s in (1, -1) for mag in (1.9e-10, 5e-324, 1e-300)]
    W = np.vstack([rows, 1.9e-10 * rng.normal(size=(200, 6)), np.zeros((3, 6))])
    b = allocate_batch(p, W, solver="barrier")
    assert bad_rows(check_batch(p, W, b)) == 0
    for U in W[:12]:
        r = allocate(p, U, solver="barrier")
        assert r.status in set(AllocationStatus)


def test_near_collinear_design_meets_equation_10_or_says_undecided():
    """sigma_min / sigma_max ~ 5e-7: every 'optimal' meets |B Lambda + U| <= 1e-9 max(1, |U|) in N."""
    p = _near_collinear()
    s = np.linalg.svd(p.B, compute_uv=False)
    assert p.actuation.rank == 6 and s[-1] / s[0] < 1e-6
    rng = np.random.default_rng(5)
    from tests.allocation.conftest import feasible_wrenches

    W = np.vstack([feasible_wrenches(p, rng, 300), hostile_wrenches(p, rng, 2000)[0]])
    for solver in ("barrier", "dual"):
        b = allocate_batch(p, W, solver=solver)
        assert bad_rows(check_batch(p, W, b)) == 0
        assert b.feasible[:300].sum() >= 295
        for U in W[:40]:
            r = allocate(p, U, solver=solver)
            if r.feasible:
                assert np.abs(p.B @ r.Lambda.ravel() + U).max() <= 1e-9 * max(1.0, np.abs(U).max())


@pytest.mark.parametrize("solver", ["barrier", "dual", "closed-form", "socp"])
def test_non_finite_wrenches_are_argument_errors(solver):
    p = load_design("s2q-prototype" if solver == "closed-form" else "s3q-prototype").platform
    for bad in (np.nan, np.inf, -np.inf):
        U = p.G().copy()
        U[2] = bad
        with pytest.raises(ArgumentError):
            allocate(p, U, solver=solver)
        with pytest.raises(ArgumentError):
            allocate_batch(p, U[None], solver=solver)
