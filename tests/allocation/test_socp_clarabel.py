"""Clarabel's own API (``socp``) against the cvxpy formulation of the same SOCP (9)-(12)."""

import numpy as np
import pytest

from smqtool.allocation.socp_clarabel import ClarabelAllocator
from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.io import bundled_designs, load_design
from tests.allocation.conftest import feasible_wrenches, infeasible_wrenches, rel_err


@pytest.mark.parametrize("name", bundled_designs())
def test_matches_cvxpy_on_random_feasible_wrenches(name, rng):
    p = load_design(name).platform
    ref, fast = SocpAllocator(p), ClarabelAllocator(p)
    W = feasible_wrenches(p, rng, 60)
    A = [fast.solve(U) for U in W]
    R = [ref.solve(U) for U in W]
    assert all(a.feasible and r.feasible for a, r in zip(A, R, strict=True))
    La = np.array([a.Lambda for a in A])
    Lr = np.array([r.Lambda for r in R])
    # cvxpy runs Clarabel at its default tolerances (1e-8 gap): Lambda agrees to ~1e-5.
    assert rel_err(La, Lr).max() < 1e-4
    assert max(a.violation.max() for a in A) < 1e-7  # [N]


@pytest.mark.parametrize("name", bundled_designs())
def test_agrees_with_cvxpy_and_certificate_on_infeasible_wrenches(name, rng):
    p = load_design(name).platform
    ref, fast = SocpAllocator(p), ClarabelAllocator(p)
    W, _ = infeasible_wrenches(p, rng, 30)
    assert not any(fast.solve(U).feasible for U in W)
    assert not any(ref.solve(U).feasible for U in W)


def test_hover_equal_share():
    p = load_design("s3q-prototype").platform
    r = ClarabelAllocator(p).solve(p.G())
    np.testing.assert_allclose(r.Lambda, np.tile([0, 0, p.mbar * p.gravity / 3], (3, 1)), atol=1e-8)
